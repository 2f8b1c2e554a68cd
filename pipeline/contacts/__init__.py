"""The ``contacts`` stage: which hold each hand and foot is on, from when to when (thesis §2.3.2)."""

from pipeline.contacts._config import ContactsConfig
from pipeline.contacts._detect import ContactsResult, detect_contacts, with_intervals
from pipeline.contacts._evaluate import label_agreement, name_holds, score_sets, set_edit_distance
from pipeline.contacts._holds import merge_holds
from pipeline.contacts._sets import ContactSetRow, contact_sets
from pipeline.contacts._stage import LIMBS, Contacts, holds_seen, load_contacts, map_limbs, run_stage, tracked
from pipeline.contacts._stillness import Interval, limb_intervals, smooth_path, still_position

__all__ = [
    "LIMBS",
    "ContactSetRow",
    "Contacts",
    "ContactsConfig",
    "ContactsResult",
    "Interval",
    "contact_sets",
    "detect_contacts",
    "holds_seen",
    "label_agreement",
    "limb_intervals",
    "load_contacts",
    "map_limbs",
    "merge_holds",
    "name_holds",
    "run_stage",
    "score_sets",
    "set_edit_distance",
    "smooth_path",
    "still_position",
    "tracked",
    "with_intervals",
]
