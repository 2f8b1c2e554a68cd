"""Is the physics evidence for the contacts? A measurement (issues #16 and #15), not a pipeline mode. Prints JSON.

    .venv/bin/python scripts/bench_contacts_physics.py [--work DIR] [--out result.json] [--refresh]
        [--clips gym_bouldering cypher moonboard_bluebird] [--scenes static_vertical pan_tall]

Per real clip with hand labels (``fixtures/labels/<clip>_intervals.csv``; the MoonBoard with its wall
file, as ``bench_body_fit.clip_config`` sets it up), and per synthetic scene (the renderer's truth
``in_contact`` as the labels; AUC and the stage's scores only, never in the fit):

1. **The motion** (``fits``). video -> wall -> pose2d -> contacts -> keyposes through the stage
   framework (cached in ``--work``), then the pipeline's own *kinematic* body fit (``bodyfit`` with
   ``physics: false``), pinned where the contacts stage has a limb on a hold (``pins``). No label enters
   the evidence. The control for circularity, ``no_pins``: the same fit with ``pin_sigma_m`` 1000 m
   (the stage's contacts then only seed the first frames' keypose). An oracle, ``label_pins`` (real
   clips, AUC only): the fit pinned as the HAND LABELS say (``bench_body_fit_labels.labelled_contacts``),
   to tell whether a better motion would make better evidence; it uses the labels. ``truth``
   (synthetic scenes, AUC only): the renderer's own motion (``truth.npz`` ``q``), no fit at all.
2. **The forces**, the dynamics kernel (``pipeline.dynamics``: its finite differences, terms, QP and
   default weighting, the foot cones and the stage's heel hooks) on that motion. Per frame and limb, the
   norm of the limb's contact force over body weight, ``force/...``:
   - ``all/<alpha>``: every limb available in every frame at its fitted point, all four at the same
     availability alpha in ``PRICE_ALPHA`` (eq. 3.8: a force weight of 1e-4 ... 1e4 per N²), so that
     the QP splits the load the motion needs between all four, from the torques deciding (1, the
     dynamics' weight for a limb in contact) to the least force (0);
   - ``hold/<d>``, ``wall/<d>``: alpha 1 only where the fitted contact point is within ``d`` m
     (``GATE_M``) of a hold of the contacts stage's ``holds.csv`` or of the wall plane, else 0 (the
     limb counts as off there, whatever the QP puts on it);
   - ``without``: the force the QP still puts at a limb made unavailable (weight 1e4 per N²) while the
     other three are available: the motion cannot be carried at the dynamics' price without it;
   - ``all_cones``, ``without_cones``: the same with the hands unilateral too, in the heel hook's cone
     (a hold's reaction on a gripping hand points up and into the wall; the dynamics stage's hands
     are bilateral);
   - ``stage``: the force at each limb the contacts stage has off (availability 0), the others as the
     dynamics stage has them (the stage's intervals, eq. 3.8 ramps): what the stage's contacts lack.
   ``unsolved_share``: share of the climb proper's limb-frames in which that QP had no solution (NaN:
   no evidence, off in every rule). Each clip's evidence is saved as ``<work>/<clip>/physics_evidence.npz``
   (``--refresh`` recomputes it); ``cpu_s``: its CPU seconds, per clip, when computed in this run.
3. **The decision** per limb and video frame of the climb proper (the dynamics' span; outside it there
   is no physics and every method keeps the stage's state; a video frame takes the nearest dynamics
   frame), ``rules``: on where the force ``>= theta`` body weights (``THETA_BW``), then on-runs shorter
   than ``min_run`` frames (``MIN_RUN``) dropped, with:
   - ``physics``: ``all/<alpha>``, alpha a parameter (3 parameters); ``physics_slow``: ``all/1.0`` and
     the fitted contact point's speed ``<= speed`` m/s (``SPEED_M_S``; 3); ``physics_hold`` /
     ``physics_wall``: ``hold/<gate_m>`` / ``wall/<gate_m>`` (3);
   - ``needed``: ``without`` (2); ``needed_hold``: ``without`` and the fitted point within ``hold_m`` of
     a hold (3); ``needed_cones``: ``without_cones`` (2); ``needed_given_stage``: ``stage`` (2, only as
     ``stage_or_``);
   - ``near_hold``: the control without physics: the fitted point within ``hold_m`` of a hold (2);
   - ``stage_or_<rule>``: the contacts stage's contact, or the rule's (the physics can only add);
   - ``selected``: the rule itself chosen with its parameters.
   Parameters (and for ``selected`` the rule) are chosen on the grids by the mean over the TWO OTHER
   clips of (event F1 + support agreement) / 2 (``training_objective``; leave one clip out) and scored
   on the held-out clip; ``params`` says what was chosen.
4. **The scores**, with ``score_contacts``' own functions (``pipeline.contacts._events.score_limbs``)
   against the labels: ``f1`` (event F1 within +-3 frames, all limbs), ``support`` (share of labelled
   frames whose on/off state agrees), over the whole clip (``whole``, with ``per_limb_f1``) and over the
   climb proper only (``climb``, labels outside it unscored); ``stage``: the contacts stage's own, the
   same way. ``contacts_class``: of the limb-frames of the climb proper that the labels have on and the
   stage off (``frames``; the "contacts" class of the unsupported frames), the share the method has on
   (``recall``); ``false_on``: limb-frames the method adds (stage off) where the labels say off,
   ``frames``, and ``share`` of the climb proper's labelled-off, stage-off limb-frames.
   ``circularity`` (rules ``physics`` and ``needed``, parameters held out): the share of the climb
   proper's limb-frames it has on, by label (on / off) and by the stage's state (the fit pins the
   limbs the stage has on, so a pinned limb may look "needed"). ``auc`` (parameter free): per force,
   limbs (``feet``, ``hands``, ``all``) and the stage's state (``all``, ``stage_off``, ``stage_on``), the
   probability that a limb-frame of the climb proper the labels have on gets a larger force than one
   they have off (Mann-Whitney U / (n_on n_off); 0.5: no evidence; None: a side is empty).

``unsupported_pick`` (parameter free): the frames of the climb proper that the dynamics calls
unsupported with the stage's contacts (``force/stage`` summed over the limbs above the dynamics' 0.05
body weights), and whether the labels have the limb carrying most of that force on, off or unknown.

``load_1min`` is ``os.getloadavg()[0]`` at the end.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.stats import mannwhitneyu

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from bench_body_fit import clip_config, upstream  # noqa: E402
from bench_body_fit_labels import labelled_contacts  # noqa: E402

from pipeline.body import LIMBS, body_data, build_body_model, contact_points  # noqa: E402
from pipeline.bodyfit import run_stage as run_bodyfit  # noqa: E402
from pipeline.config import PipelineConfig  # noqa: E402
from pipeline.contacts import Contacts, load_contacts  # noqa: E402
from pipeline.contacts._events import score_limbs  # noqa: E402
from pipeline.contacts._labels import read_interval_labels  # noqa: E402
from pipeline.dynamics._cones import hook_normal  # noqa: E402
from pipeline.dynamics._derivatives import finite_differences  # noqa: E402
from pipeline.dynamics._io import hook_frames, read_intervals, read_trajectory  # noqa: E402
from pipeline.dynamics._terms import dynamics_terms  # noqa: E402
from pipeline.dynamics._trajectory import configured_contacts, regular_dt, solve_configured  # noqa: E402
from pipeline.dynamics._weights import analysis_availability  # noqa: E402
from pipeline.wall import load_wall  # noqa: E402

LABELS = ROOT / "fixtures" / "labels"
CLIPS = ("gym_bouldering", "cypher", "moonboard_bluebird")
SCENES = ("static_vertical", "pan_tall")
FITS = {"pins": {}, "no_pins": {"pin_sigma_m": 1000.0}}
THETA_BW = (0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6)
MIN_RUN = (1, 3, 5, 8)
SPEED_M_S = (0.3, 0.6, 1.0, 2.0)
GATE_M = (0.1, 0.2, 0.3)
#: availabilities of all four limbs alike (eq. 3.8: force weight 1e-4, 1, 100, 1e4 per N²): from the
#: torques deciding the split (1, the dynamics' weight for a limb in contact) to the least force (0)
PRICE_ALPHA = (1.0, 0.5, 0.25, 0.0)


def clip_evidence(name: str, work: Path) -> dict[str, np.ndarray]:
    """Step 1-2 of the module docstring for clip ``name``: per video frame (N) and limb, the stage's
    state, the labels and, per fit, the forces, the fitted points' distance from a hold and speed."""
    config, clip, scene = clip_config(name)
    arts = upstream(clip, config, work / name)
    contacts = load_contacts(arts["contacts"])
    if scene is None:
        labels = read_interval_labels(LABELS / f"{name}_intervals.csv", len(contacts.t))
    else:  # a synthetic scene: the renderer's truth
        labels = np.load(scene / "truth.npz")["in_contact"].astype(int)
    out = {"stage_on": contacts.hold_per_frame >= 0, "labels": labels}
    fits = FITS | ({"label_pins": {}} if scene is None else {})
    for fit, update in fits.items():
        settings = config.bodyfit.model_copy(update={"physics": False, **update})
        with tempfile.TemporaryDirectory() as tmp:
            fit_arts = arts
            if fit == "label_pins":  # the oracle: the body fit pinned as the hand labels say
                fit_arts = arts | {"contacts": labelled_contacts(name, arts, Path(tmp) / "labelled", config.contacts)}
            run_bodyfit(settings, config.dynamics, inputs=fit_arts, out=Path(tmp) / "bodyfit")
            t, q = read_trajectory(Path(tmp) / "bodyfit" / "trajectory.npz", build_body_model(config.climber).nq)
        out |= {f"{fit}/{k}": v for k, v in motion_evidence(t, q, config, arts, contacts).items()}
    if scene is not None:  # the renderer's own motion: what the physics says without the fit's errors
        truth = np.load(scene / "truth.npz")
        out |= {f"truth/{k}": v for k, v in motion_evidence(truth["t"], truth["q"], config, arts, contacts).items()}
    return out


class LimbForces:
    """The dynamics kernel's QP on one fitted motion (module docstring, step 2)."""

    def __init__(self, t: np.ndarray, q: np.ndarray, config: PipelineConfig, normal: np.ndarray, hooks: np.ndarray):
        self.body, self.config, self.normal, self.hooks = build_body_model(config.climber), config, normal, hooks
        v, a = finite_differences(self.body, q, regular_dt(t))
        self.terms = dynamics_terms(self.body, body_data(self.body), q, v, a)

    def __call__(self, alpha: np.ndarray, hand_cones: bool = False) -> np.ndarray:
        """(M, 4) each limb's contact force over body weight with availabilities ``alpha`` (M, 4), NaN in
        frames the QP cannot solve; ``hand_cones``: the hands unilateral too, in the heel hook's cone (a
        hold's reaction on a gripping hand points up and into the wall), not bilateral as in the dynamics."""
        dyn = self.config.dynamics
        spec = configured_contacts(np.asarray(alpha, float), dyn, self.normal, self.hooks)
        if hand_cones:
            normals = np.array(np.broadcast_to(spec.normals, (len(alpha), 4, 3)))
            normals[:, 2:] = hook_normal(dyn.foot_tilt_deg, self.normal)
            spec = replace(spec, normals=normals, unilateral=np.ones(4, bool))
        f = solve_configured(self.body, self.terms, spec, dyn).f
        return np.linalg.norm(f, axis=2) / (self.body.mass * 9.81)


def motion_evidence(t: np.ndarray, q: np.ndarray, config: PipelineConfig, arts: dict, contacts: Contacts) -> dict:
    """The evidence of one fitted motion ``t`` (M,), ``q`` (M, nq) at the video's frames (N,), NaN
    outside the climb proper (``climb``): the forces, ``to_hold`` and ``speed`` of the fitted points."""
    normal = load_wall(arts["wall"]).normal
    forces = LimbForces(t, q, config, normal, hook_frames(contacts.intervals_csv, t))
    body = forces.body
    points = contact_points(body, body_data(body), q)  # (M, 4, 3) the fitted contact points
    to_hold = np.linalg.norm(points[:, :, None] - contacts.holds[None, None], axis=3).min(axis=2, initial=np.inf)
    to_wall = points @ normal
    speed = np.zeros((len(t), 4))
    speed[1:-1] = np.linalg.norm(points[2:] - points[:-2], axis=2) / (t[2:] - t[:-2])[:, None]
    ones = np.ones((len(t), 4))
    raw = {"speed": speed, "to_hold": to_hold, "force/all_cones": forces(ones, True)}
    for level in PRICE_ALPHA:  # the same availability for all four limbs, so the same price per N²
        raw[f"force/all/{level}"] = forces(ones * level)
    for gate, dist in (("hold", to_hold), ("wall", to_wall)):
        for d in GATE_M:
            raw[f"force/{gate}/{d}"] = np.where(dist <= d, forces(dist <= d), 0.0)
    for key, cones in (("without", False), ("without_cones", True)):  # the others available, this one not
        raw[f"force/{key}"] = np.stack([forces(ones * (np.arange(4) != j), cones)[:, j] for j in range(4)], axis=1)
    # at the limbs the stage has off, the others as the dynamics stage has them (its eq. 3.8 ramps)
    alpha = analysis_availability(t, read_intervals(contacts.intervals_csv), config.dynamics.transition_s)
    raw["force/stage"] = np.where(alpha <= 0, forces(alpha), 0.0)
    # video frame -> the nearest dynamics frame, inside the climb proper only
    video_t = contacts.t
    climb = (video_t >= t[0] - 1e-6) & (video_t <= t[-1] + 1e-6)
    nearest = np.clip(np.searchsorted(t, video_t), 1, len(t) - 1)
    nearest -= (video_t - t[nearest - 1]) < (t[nearest] - video_t)
    return {"climb": climb} | {k: np.where(climb[:, None], x[nearest], np.nan) for k, x in raw.items()}


def drop_short_runs(on: np.ndarray, min_run: int) -> np.ndarray:
    """``on`` (N, 4) bool with every run of True shorter than ``min_run`` frames set False."""
    out = on.copy()
    for j in range(on.shape[1]):
        edges = np.diff(np.r_[0, on[:, j].astype(int), 0])
        for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True):
            if b - a < min_run:
                out[a:b, j] = False
    return out


#: base rule -> (its force, its extra gate): module docstring, step 3
BASES = {
    "physics": ("all", "alpha"),
    "physics_slow": ("all", "speed"),
    "physics_hold": ("hold", "gate_m"),
    "physics_wall": ("wall", "gate_m"),
    "needed": ("without", None),
    "needed_hold": ("without", "hold_m"),
    "needed_cones": ("without_cones", None),
    "needed_given_stage": ("stage", None),
    "near_hold": (None, "hold_m"),  # the control: the fitted point's distance from a hold alone, no force
}
RULES = tuple([b for b in BASES if b != "needed_given_stage"] + [f"stage_or_{b}" for b in BASES])


def rule_grid(rule: str) -> list[dict]:
    """The parameter combinations of ``rule`` (module docstring, step 3)."""
    force, gate = BASES[rule.removeprefix("stage_or_")]
    axes = {"theta": THETA_BW, "min_run": MIN_RUN} if force is not None else {"min_run": MIN_RUN}
    if gate is not None:
        axes[gate] = {"speed": SPEED_M_S, "alpha": PRICE_ALPHA}.get(gate, GATE_M)
    return [dict(zip(axes, values, strict=True)) for values in itertools.product(*axes.values())]


def decide(ev: dict, fit: str, rule: str, p: dict) -> np.ndarray:
    """(N, 4) bool: the limbs ``rule`` with parameters ``p`` has on (the stage's state outside the climb proper)."""
    force, gate = BASES[rule.removeprefix("stage_or_")]
    level = p.get("gate_m", p.get("alpha", 1.0 if force == "all" else None))
    key = f"{fit}/force/{force}" + ("" if level is None else f"/{level}")
    on = np.ones_like(ev["stage_on"]) if force is None else np.nan_to_num(ev[key]) >= p["theta"]
    if gate == "speed":
        on &= np.nan_to_num(ev[f"{fit}/speed"], nan=np.inf) <= p["speed"]
    if gate == "hold_m":
        on &= np.nan_to_num(ev[f"{fit}/to_hold"], nan=np.inf) <= p["hold_m"]
    on = drop_short_runs(on, p["min_run"])
    if rule.startswith("stage_or_"):
        on |= ev["stage_on"]
    climb = ev[f"{fit}/climb"]
    return np.where(climb[:, None], on, ev["stage_on"])


def objective(ev: dict, on: np.ndarray) -> float:
    s = score_limbs(on, ev["labels"], LIMBS)["all"]
    return (np.nan_to_num(s["f1"]) + s["support_agreement"]) / 2


def scores(ev: dict, fit: str, on: np.ndarray) -> dict:
    """Step 4 of the module docstring for one method's decision ``on`` (N, 4)."""
    labels, stage, climb = ev["labels"], ev["stage_on"], ev[f"{fit}/climb"][:, None]
    in_climb = np.where(climb, labels, -1)
    whole, proper = score_limbs(on, labels, LIMBS), score_limbs(on, in_climb, LIMBS)
    missing = climb & (labels == 1) & ~stage  # the "contacts" class
    added_false = climb & (labels == 0) & ~stage
    return {
        "whole": {"f1": round(whole["all"]["f1"], 3), "support": round(whole["all"]["support_agreement"], 3),
                  "per_limb_f1": {k: round(whole[k]["f1"], 2) for k in LIMBS}},
        "climb": {"f1": round(proper["all"]["f1"], 3), "support": round(proper["all"]["support_agreement"], 3)},
        "contacts_class": {"frames": int(missing.sum()),
                           "recall": round(float(on[missing].mean()), 3) if missing.any() else None},
        "false_on": {"frames": int((on & added_false).sum()),
                     "share": round(float(on[added_false].mean()), 3) if added_false.any() else None},
    }  # fmt: skip


def circularity(ev: dict, fit: str, on: np.ndarray) -> dict:
    """Share of limb-frames of the climb proper ``on``, by label and by the stage's state."""
    labels, stage, climb = ev["labels"], ev["stage_on"], ev[f"{fit}/climb"][:, None]
    out = {}
    for lab, lab_name in ((1, "label_on"), (0, "label_off")):
        for st, st_name in ((True, "stage_on"), (False, "stage_off")):
            cell = climb & (labels == lab) & (stage == st)
            share = round(float(on[cell].mean()), 3) if cell.any() else None
            out[f"{lab_name}/{st_name}"] = {"frames": int(cell.sum()), "physics_on": share}
    return out


def auc(ev: dict, fit: str) -> dict:
    """P(force of a labelled-on limb-frame > a labelled-off one's) over the climb proper, per force
    (``all``, ``without``, ``stage``), limbs (feet, hands, all) and the stage's state (all, off, on)."""
    labels, stage = ev["labels"], ev["stage_on"]
    out = {}
    for force in (*(f"all/{level}" for level in PRICE_ALPHA), "all_cones", "without", "without_cones", "stage"):
        f = ev[f"{fit}/force/{force}"]
        climb = ev[f"{fit}/climb"][:, None] & np.isfinite(f)
        for limbs, cols in (("feet", [0, 1]), ("hands", [2, 3]), ("all", [0, 1, 2, 3])):
            mask = np.zeros_like(climb)
            mask[:, cols] = True
            for st, where in (("all", climb & mask), ("stage_off", climb & mask & ~stage),
                              ("stage_on", climb & mask & stage)):  # fmt: skip
                if st == "all" and limbs == "all":  # frames the QP could not solve: no evidence either way
                    out[f"{force}/unsolved_share"] = round(float(np.mean(~np.isfinite(f[ev[f"{fit}/climb"]]))), 3)
                on, off = f[where & (labels == 1)], f[where & (labels == 0)]
                value = mannwhitneyu(on, off).statistic / (len(on) * len(off)) if len(on) and len(off) else None
                out[f"{force}/{limbs}/{st}"] = None if value is None else round(float(value), 3)
    return out


def unsupported_pick(ev: dict, fit: str, tol_bw: float = 0.05) -> dict:
    """The frames of the climb proper the dynamics calls unsupported with the stage's contacts (more
    than ``tol_bw``, the dynamics' ``unsupported_tol_bw``, at limbs the stage has off), and how the
    labels have the limb carrying most of that force: on (the "contacts" class), off, unknown."""
    force, climb = np.nan_to_num(ev[f"{fit}/force/stage"]), ev[f"{fit}/climb"]
    frames = np.flatnonzero(climb & (force.sum(axis=1) > tol_bw))
    picked = ev["labels"][frames, force[frames].argmax(axis=1)]
    return {"frames": len(frames), "share": round(len(frames) / int(climb.sum()), 4),
            "label_on": int((picked == 1).sum()), "label_off": int((picked == 0).sum()),
            "label_unknown": int((picked == -1).sum())}  # fmt: skip


def held_out(evidence: dict[str, dict], fit: str) -> dict[str, dict]:
    """Per rule and clip: the parameters fitted on the other clips and the held-out decision's scores;
    ``selected``: the rule too chosen on the other clips (the best training objective of all rules)."""
    grid = [(rule, p) for rule in RULES for p in rule_grid(rule)]
    table = {name: np.array([objective(ev, decide(ev, fit, rule, p)) for rule, p in grid])
             for name, ev in evidence.items()}  # fmt: skip
    out: dict[str, dict] = {rule: {} for rule in (*RULES, "selected")}
    for name, ev in evidence.items():
        training = np.mean([table[n] for n in evidence if n != name], axis=0)
        for rule in (*RULES, "selected"):
            rows = [i for i, (r, _) in enumerate(grid) if rule in (r, "selected")]
            best_rule, best = grid[rows[int(np.argmax(training[rows]))]]
            on = decide(ev, fit, best_rule, best)
            params = best | ({"rule": best_rule} if rule == "selected" else {})
            objective_ = round(float(training[rows].max()), 4)
            out[rule][name] = {"params": params, "training_objective": objective_, **scores(ev, fit, on)}
            if rule in ("physics", "needed"):
                out[rule][name]["circularity"] = circularity(ev, fit, on)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "climbtime_bench_contacts_physics")
    parser.add_argument("--clips", nargs="*", default=list(CLIPS), help="real clips with hand labels")
    parser.add_argument("--scenes", nargs="*", default=list(SCENES), help="synthetic scenes (AUC only)")
    parser.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    parser.add_argument("--refresh", action="store_true", help="recompute the saved evidence")
    args = parser.parse_args()
    for name in args.clips:
        if not (LABELS / f"{name}_intervals.csv").is_file():
            parser.error(f"{name}: no hand labels {LABELS}/{name}_intervals.csv")
    evidence, cpu = {}, {}
    for name in (*args.clips, *args.scenes):
        saved = args.work / name / "physics_evidence.npz"
        if args.refresh or not saved.is_file():
            t0 = time.process_time()
            ev = clip_evidence(name, args.work)
            cpu[name] = round(time.process_time() - t0, 1)
            np.savez(saved, **ev)
        with np.load(saved) as z:
            evidence[name] = {k: z[k] for k in z.files}
    real = {name: evidence[name] for name in args.clips}
    result: dict = {
        "clips": args.clips,
        "scenes": args.scenes,
        "cpu_s": cpu,
        "stage": {},
        "auc": {},
        "unsupported_pick": {},
        "fits": {},
    }
    for name, ev in evidence.items():
        result["stage"][name] = scores(ev, "pins", ev["stage_on"])
        result["auc"][name] = {fit: auc(ev, fit) for fit in (*FITS, "label_pins", "truth") if f"{fit}/climb" in ev}
        result["unsupported_pick"][name] = {fit: unsupported_pick(ev, fit) for fit in FITS}
    for fit in FITS:
        result["fits"][fit] = held_out(real, fit)
    result["load_1min"] = os.getloadavg()[0]
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
