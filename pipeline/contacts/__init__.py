"""The ``contacts`` stage: which hold each hand and foot is on, from when to when (thesis §2.3.2)."""

from pipeline.contacts._climber import (
    check_climber_seen,
    check_climber_size,
    climber_frames,
    climber_torso_m,
    torso_on_wall_m,
)
from pipeline.contacts._config import ContactsConfig
from pipeline.contacts._decode import decode_states, limb_contacts
from pipeline.contacts._detect import ContactsResult, detect_contacts
from pipeline.contacts._evaluate import label_agreement, name_holds, score_sets, set_edit_distance
from pipeline.contacts._features import FEATURES, limb_features
from pipeline.contacts._flow import limb_flow_speeds
from pipeline.contacts._holds import merge_holds
from pipeline.contacts._intervals import Interval
from pipeline.contacts._model import ContactModel, LabelledLimb, fit_contact_model, load_contact_model, model_digest
from pipeline.contacts._sets import ContactSetRow, contact_sets
from pipeline.contacts._stage import (
    LIMBS,
    Contacts,
    LimbEvidence,
    holds_seen,
    limb_evidence,
    load_contacts,
    map_limbs,
    run_stage,
)

__all__ = [
    "FEATURES",
    "LIMBS",
    "ContactModel",
    "ContactSetRow",
    "Contacts",
    "ContactsConfig",
    "ContactsResult",
    "Interval",
    "LabelledLimb",
    "LimbEvidence",
    "check_climber_seen",
    "check_climber_size",
    "climber_frames",
    "climber_torso_m",
    "contact_sets",
    "decode_states",
    "detect_contacts",
    "fit_contact_model",
    "holds_seen",
    "label_agreement",
    "limb_contacts",
    "limb_evidence",
    "limb_features",
    "limb_flow_speeds",
    "load_contact_model",
    "load_contacts",
    "map_limbs",
    "merge_holds",
    "model_digest",
    "name_holds",
    "run_stage",
    "score_sets",
    "set_edit_distance",
    "torso_on_wall_m",
]
