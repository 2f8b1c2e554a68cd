"""The ``contacts`` stage: which hold each hand and foot is on, from when to when (thesis §2.3.2)."""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_climber": [
            "check_climber_seen",
            "check_climber_size",
            "climber_frames",
            "climber_torso_m",
            "torso_on_wall_m",
        ],
        "_config": ["ContactsConfig"],
        "_decode": ["decode_states", "limb_contacts"],
        "_detect": ["ContactsResult", "detect_contacts"],
        "_evaluate": ["label_agreement", "name_holds", "score_sets", "set_edit_distance"],
        "_features": ["FEATURES", "limb_features"],
        "_flow": ["limb_flow_speeds"],
        "_holds": ["merge_holds"],
        "_intervals": ["Interval"],
        "_model": ["ContactModel", "LabelledLimb", "fit_contact_model", "load_contact_model", "model_digest"],
        "_sets": ["ContactSetRow", "contact_sets"],
        "_stage": [
            "Contacts",
            "LIMBS",
            "LimbEvidence",
            "holds_seen",
            "limb_evidence",
            "load_contacts",
            "map_limbs",
            "run_stage",
        ],
    },
)
