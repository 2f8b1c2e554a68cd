"""Bad inputs and faults against ``climbtime`` (issue 18): a table of cases, each with the exit code
it must end with and a message that names the problem; no case may show a Python traceback.

Exit codes (``pipeline.errors``): 2 usage, 3 bad input, 4 the input cannot support an answer,
5 run folder / file system. Every case runs the real command line (``pipeline.cli.main``) in
this process, on files it writes into a temporary folder.
"""

from __future__ import annotations

import pickle
import shutil
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import av
import numpy as np
import pytest
import yaml

from pipeline.body import ClimberConfig, build_body_model
from pipeline.cli import main

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "fixtures" / "demo"
ROUTE = ROOT / "fixtures" / "routes" / "boulder_deadpoint.yaml"
NQ = build_body_model(ClimberConfig()).nq  # the body model's configuration size


@dataclass(frozen=True)
class Case:
    """One bad input: ``make(tmp)`` writes its files and returns the command's arguments."""

    name: str
    make: Callable[[Path], list[str]]
    code: int
    message: str  # a regex the error message must match


def _write(path: Path, text: str | bytes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def _clip(path: Path, frames: int, size: tuple[int, int] = (64, 48)) -> Path:
    with av.open(str(path), "w") as out:
        stream = out.add_stream("mpeg4", rate=25)
        stream.width, stream.height, stream.pix_fmt = size[0], size[1], "yuv420p"
        for k in range(frames):
            image = np.full((size[1], size[0], 3), 40 + 10 * k, np.uint8)
            out.mux(stream.encode(av.VideoFrame.from_ndarray(image, format="rgb24")))
        out.mux(stream.encode())
    return path


def _yaml(path: Path, data) -> Path:
    return _write(path, yaml.safe_dump(data))


# --- the clip ---------------------------------------------------------------------------------


def _run(clip: Callable[[Path], Path], *extra: str) -> Callable[[Path], list[str]]:
    return lambda tmp: ["run", str(clip(tmp)), "--out", str(tmp / "run"), *extra]


def _missing(option: str, name: str) -> Callable[[Path], list[str]]:
    """The demo clip run with ``option`` naming a file that does not exist."""
    return lambda tmp: ["run", str(DEMO / "clip.mp4"), "--out", str(tmp / "run"), option, str(tmp / name)]


def _truncated(tmp: Path) -> Path:
    return _write(tmp / "cut.mp4", (DEMO / "clip.mp4").read_bytes()[:2000])


def _png(tmp: Path) -> Path:
    import cv2

    path = tmp / "photo.png"
    cv2.imwrite(str(path), np.full((120, 160, 3), 128, np.uint8))
    return path


def _jpeg(tmp: Path) -> Path:
    import cv2

    path = tmp / "photo.jpg"
    cv2.imwrite(str(path), np.full((120, 160, 3), 128, np.uint8))
    return path


CLIP_CASES = [
    Case("clip missing", _run(lambda t: t / "nope.mp4"), 3, r"nope\.mp4: clip file not found"),
    Case("clip empty", _run(lambda t: _write(t / "empty.mp4", b"")), 3, r"the file is empty"),
    Case("clip is text", _run(lambda t: _write(t / "notes.mp4", "a text file\n" * 30)), 3, r"not a (readable )?video"),
    Case("clip is a .txt", _run(lambda t: _write(t / "notes.txt", "line\n" * 100)), 3, r"not a (readable )?video"),
    Case(
        "clip is random bytes",
        _run(lambda t: _write(t / "noise.mp4", np.random.default_rng(0).bytes(5000))),
        3,
        r"not a (readable )?video",
    ),
    Case("clip truncated", _run(_truncated), 3, r"not a readable video|no frames|empty or truncated"),
    Case("clip is a PNG", _run(_png), 3, r"not a video clip .*image"),
    Case("clip is a JPEG", _run(_jpeg), 3, r"not a video clip .*image"),
    Case("clip of one frame", _run(lambda t: _clip(t / "one.mp4", 1)), 3, r"1 frame\(s\); a climb needs"),
    Case("clip of 16x16 px", _run(lambda t: _clip(t / "tiny.mp4", 5, (16, 16))), 3, r"16x16 px; at least"),
    Case("clip is a folder", _run(lambda t: (t / "dir.mp4").mkdir() or t / "dir.mp4"), 3, r"clip file not found"),
]

# --- where the run goes ----------------------------------------------------------------------


def _out_is_file(tmp: Path) -> list[str]:
    return ["run", str(DEMO / "clip.mp4"), "--out", str(_write(tmp / "afile", "x"))]


def _out_under_file(tmp: Path) -> list[str]:
    return ["run", str(DEMO / "clip.mp4"), "--out", str(_write(tmp / "afile", "x") / "run")]


OUT_CASES = [
    Case("--out is a file", _out_is_file, 3, r"--out is a file"),
    Case("--out under a file", _out_under_file, 5, r"not a directory|is a file"),
    Case("demo --out is a file", lambda t: ["demo", "--out", str(_write(t / "afile", "x"))], 3, r"--out is a file"),
]

# --- config files ------------------------------------------------------------------------------


def _with_config(data_or_text) -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        path = tmp / "run.yaml"
        _write(path, data_or_text) if isinstance(data_or_text, str | bytes) else _yaml(path, data_or_text)
        return ["run", str(DEMO / "clip.mp4"), "--out", str(tmp / "run"), "--config", str(path)]

    return make


CONFIG_CASES = [
    Case(
        "config missing",
        _missing("--config", "no.yaml"),
        3,
        r"no\.yaml: config file not found",
    ),
    Case("config not YAML", _with_config("a: [1, 2\nb: }"), 3, r"not valid YAML"),
    Case("config not UTF-8", _with_config(b"contacts:\n  foot_reach: \xff\xfe\n"), 3, r"not UTF-8"),
    Case("config is a list", _with_config("- 1\n- 2\n"), 3, r"expected a mapping"),
    Case("config python tag", _with_config("a: !!python/object/apply:os.system ['true']\n"), 3, r"not valid YAML"),
    Case("config unknown section", _with_config({"nonsense": {"a": 1}}), 3, r"nonsense: unknown key"),
    Case("config unknown key", _with_config({"contacts": {"foot_rech": 1.0}}), 3, r"contacts\.foot_rech: unknown key"),
]
#: One bad value per stage section: NaN, infinity, a wrong type, out of range (the key is named).
BAD_VALUES = [
    ("contacts", "foot_reach"),
    ("contacts", "hold_merge_radius_m"),
    ("pose2d", "detect_min_score"),
    ("keyposes", "com_offset_m"),
    ("trajectory", "clearance_m"),
    ("dynamics", "foot_mu"),
    ("dynamics", "foot_tilt_deg"),
    ("bodyfit", "landmark_sigma"),
    ("timing", "x_min_s"),
]
for section, key in BAD_VALUES:
    for label, value, pattern in (
        (".nan", float("nan"), "finite"),
        (".inf", float("inf"), "finite"),
        ("text", "abc", "valid number|number"),
    ):
        CONFIG_CASES.append(
            Case(
                f"config {section}.{key} = {label}",
                _with_config({section: {key: value}}),
                3,
                rf"{section}\.{key}: .*({pattern})",
            )
        )

# --- wall.yaml ---------------------------------------------------------------------------------


def _with_wall(edit: Callable[[dict], None], shared_run: bool = False) -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        wall = yaml.safe_load((DEMO / "wall.yaml").read_text())
        edit(wall)
        path = _yaml(tmp / "wall.yaml", wall)
        return ["run", str(DEMO / "clip.mp4"), "--out", str(tmp / "run"), "--wall", str(path)]

    return make


def _pixel(value) -> Callable[[dict], None]:
    def edit(wall: dict) -> None:
        point = wall["references"]["points"][0]
        point["pixels"] = {key: value for key in point["pixels"]}

    return edit


WALL_CASES = [
    Case(
        "wall missing",
        _missing("--wall", "w.yaml"),
        3,
        r"w\.yaml: config file not found",
    ),
    Case("wall unknown key", _with_wall(lambda w: w.update(colour="grey")), 3, r"colour: unknown key"),
    Case("wall bad type", _with_wall(lambda w: w.update(type="curved")), 3, r"type: "),
    Case("wall tilt too steep", _with_wall(lambda w: w.update(plane={"tilt_deg": 95})), 3, r"plane\.tilt_deg"),
    Case("wall tilt NaN", _with_wall(lambda w: w.update(plane={"tilt_deg": float("nan")})), 3, r"finite"),
    Case("wall pixel NaN", _with_wall(_pixel([float("nan"), 10.0])), 3, r"finite"),
    Case("wall pixel inf", _with_wall(_pixel([10.0, float("inf")])), 3, r"finite"),
    Case("wall pixel text", _with_wall(_pixel(["x", 10.0])), 3, r"pixels"),
    Case("wall pixel one number", _with_wall(_pixel([10.0])), 3, r"pixels"),
    Case(
        "wall point without position",
        _with_wall(lambda w: w["references"]["points"][0].pop("wall_uv_m")),
        3,
        r"wall_uv_m|hole",
    ),
    Case(
        "wall bad marker dictionary",
        _with_wall(
            lambda w: w["references"].update(
                markers={"dictionary": "DICT_NOPE", "items": [{"id": 1, "size_m": 0.15, "centre_uv_m": [0, 1]}]}
            )
        ),
        3,
        r"DICT_NOPE|dictionary",
    ),
    Case("wall pixel far right", _with_wall(_pixel([5000.0, 100.0])), 3, r"outside the 640x360 frame"),
    Case("wall pixel negative", _with_wall(_pixel([100.0, -3000.0])), 3, r"outside the 640x360 frame"),
    Case(
        "wall pixel key past the clip",
        _with_wall(lambda w: w["references"]["points"][0].update(pixels={"999": [100.0, 100.0]})),
        3,
        r"outside the clip's frames",
    ),
]

# --- climber.yaml ------------------------------------------------------------------------------


def _with_climber(text: str, command: str = "run") -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        path = _write(tmp / "climber.yaml", text)
        if command == "dynamics":
            return [
                "dynamics",
                str(_traj(tmp)),
                "--climber",
                str(path),
                "--contacts",
                str(_csv(tmp)),
                "--out",
                str(tmp / "dyn"),
            ]
        return ["run", str(DEMO / "clip.mp4"), "--out", str(tmp / "run"), "--climber", str(path)]

    return make


CLIMBER_CASES = [
    Case("climber empty", _with_climber(""), 3, r"climber file needs mass_kg and height_m"),
    Case("climber mass only", _with_climber("mass_kg: 60\n"), 3, r"climber file needs height_m"),
    Case("climber height only", _with_climber("height_m: 1.6\n"), 3, r"climber file needs mass_kg"),
    Case("climber mass 0", _with_climber("mass_kg: 0\nheight_m: 1.7\n"), 3, r"mass_kg: .*greater than"),
    Case("climber 5 m tall", _with_climber("mass_kg: 60\nheight_m: 5\n"), 3, r"height_m: .*less than"),
    Case("climber mass NaN", _with_climber("mass_kg: .nan\nheight_m: 1.7\n"), 3, r"mass_kg: .*finite"),
    Case("climber mass text", _with_climber("mass_kg: heavy\nheight_m: 1.7\n"), 3, r"mass_kg: .*number"),
    Case("climber sex", _with_climber("mass_kg: 60\nheight_m: 1.7\nsex: other\n"), 3, r"sex: .*pattern"),
    Case("climber unknown key", _with_climber("mass_kg: 60\nheight_m: 1.7\nweight: 60\n"), 3, r"weight: unknown key"),
    Case("climber is a list", _with_climber("- 60\n- 1.7\n"), 3, r"expected a mapping"),
    Case(
        "climber missing",
        _missing("--climber", "c.yaml"),
        3,
        r"c\.yaml: config file not found",
    ),
    Case("dynamics climber empty", _with_climber("", "dynamics"), 3, r"mass_kg|height_m|climber"),
]

# --- --climber-box -----------------------------------------------------------------------------

BOX_CASES = [
    Case(f"climber box {box!r}", _run(lambda t: DEMO / "clip.mp4", "--climber-box", box), 3, pattern)
    for box, pattern in (
        ("1,2,3", r"four numbers"),
        ("a,b,c,d", r"four numbers"),
        ("1,2,3,4,5", r"four numbers"),
        ("nan,0,10,10", r"finite|climber_box"),
        ("5000,5000,6000,6000", r"outside the 640x360 frame"),
        ("-500,-500,-10,-10", r"outside the 640x360 frame"),
        ("", r"four numbers"),
    )
]

# --- route.yaml (climbtime optimize) -----------------------------------------------------------


def _with_route(edit: Callable[[dict], None]) -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        route = yaml.safe_load(ROUTE.read_text())
        edit(route)
        return ["optimize", str(_yaml(tmp / "route.yaml", route)), "--out", str(tmp / "opt")]

    return make


def _hold(field: str, value) -> Callable[[dict], None]:
    return lambda r: r["holds"][0].update({field: value})


ROUTE_CASES = [
    Case("route missing", lambda t: ["optimize", str(t / "r.yaml"), "--out", str(t / "o")], 3, r"r\.yaml"),
    Case("route hold NaN", _with_route(_hold("position", [0.1, float("nan"), 0.04])), 3, r"holds\.0\.position.*finite"),
    Case("route hold inf", _with_route(_hold("position", [float("inf"), 1.0, 0.04])), 3, r"holds\.0\.position.*finite"),
    Case("route hold 2D", _with_route(_hold("position", [0.1, 1.0])), 3, r"holds\.0\.position"),
    Case("route hold type", _with_route(_hold("type", "bucket")), 3, r"holds\.0\.type"),
    Case("route hold mu 0", _with_route(_hold("mu", 0.0)), 3, r"holds\.0\.mu"),
    Case("route hold normal 0", _with_route(_hold("normal", [0, 0, 0])), 3, r"normal"),
    Case("route duplicate hold", _with_route(lambda r: r["holds"].append(dict(r["holds"][0]))), 3, r"duplicate"),
    Case("route unknown hold", _with_route(lambda r: r["contact_sets"][0].update(RF="zz")), 3, r"zz"),
    Case("route one set", _with_route(lambda r: r.update(contact_sets=r["contact_sets"][:1])), 3, r"contact_sets"),
    Case(
        "route set of 3", _with_route(lambda r: r["contact_sets"].__setitem__(0, ["f1", "f2", "h1"])), 3, r"4 entries"
    ),
    Case("route no holds", _with_route(lambda r: r.update(holds=[])), 3, r"holds"),
    Case("route wall normal 0", _with_route(lambda r: r.update(wall_normal=[0, 0, 0])), 3, r"wall_normal"),
    Case("route roof", _with_route(lambda r: r.update(wall_normal=[0, -1, 0])), 3, r"roof"),
    Case("route wall normal NaN", _with_route(lambda r: r.update(wall_normal=[0, float("nan"), 1])), 3, r"finite"),
    Case("route climber mass NaN", _with_route(lambda r: r.update(climber={"mass_kg": float("nan")})), 3, r"finite"),
    Case("route unknown key", _with_route(lambda r: r.update(grade="7a")), 3, r"grade: unknown key"),
]

# --- climbtime dynamics ------------------------------------------------------------------------


def _traj(tmp: Path, **arrays) -> Path:
    n = 20
    q = np.zeros((n, NQ))
    q[:, 6] = 1.0  # unit quaternion
    data = {"t": np.arange(n) / 30.0, "q": q, **arrays}
    path = tmp / "traj.npz"
    np.savez(path, **{k: v for k, v in data.items() if v is not None})
    return path


def _csv(tmp: Path, text: str = "limb,t_start,t_end\nRF,0.0,0.5\n") -> Path:
    return _write(tmp / "contacts.csv", text)


def _climber_ok(tmp: Path) -> Path:
    return _write(tmp / "ok_climber.yaml", "mass_kg: 60\nheight_m: 1.7\n")


def _dyn(traj: Callable[[Path], Path], csv: Callable[[Path], Path] = _csv) -> Callable[[Path], list[str]]:
    return lambda t: [
        "dynamics",
        str(traj(t)),
        "--climber",
        str(_climber_ok(t)),
        "--contacts",
        str(csv(t)),
        "--out",
        str(t / "dyn"),
    ]


def _pickled(tmp: Path) -> Path:
    return _write(tmp / "traj.npz", pickle.dumps({"t": [0, 1], "q": [[0] * NQ] * 2}))


def _object_array(tmp: Path) -> Path:
    path = tmp / "traj.npz"
    np.savez(path, t=np.arange(3.0), q=np.array([{"a": 1}] * 3, dtype=object))
    return path


DYNAMICS_CASES = [
    Case("dynamics traj missing", _dyn(lambda t: t / "none.npz"), 3, r"trajectory file not found"),
    Case("dynamics traj pickled", _dyn(_pickled), 3, r"not a trajectory NPZ"),
    Case("dynamics traj object array", _dyn(_object_array), 3, r"not a trajectory NPZ"),
    Case(
        "dynamics traj random bytes",
        _dyn(lambda t: _write(t / "traj.npz", np.random.default_rng(1).bytes(999))),
        3,
        r"not a trajectory NPZ",
    ),
    Case("dynamics traj is text", _dyn(lambda t: _write(t / "traj.npz", "t,q\n1,2\n")), 3, r"not a trajectory NPZ"),
    Case(
        "dynamics traj .npy",
        _dyn(lambda t: (np.save(t / "traj.npy", np.zeros(3)), t / "traj.npy")[1]),
        3,
        r"not a trajectory NPZ",
    ),
    Case("dynamics traj without q", _dyn(lambda t: _traj(t, q=None)), 3, r"missing array 'q'"),
    Case("dynamics traj q too narrow", _dyn(lambda t: _traj(t, q=np.zeros((20, 7)))), 3, r"expected \(N,\) and"),
    Case("dynamics traj t 2D", _dyn(lambda t: _traj(t, t=np.zeros((20, 2)))), 3, r"expected \(N,\) and"),
    Case("dynamics traj NaN", _dyn(lambda t: _traj(t, t=np.r_[np.arange(19) / 30, np.nan])), 3, r"NaN or infinite"),
    Case("dynamics traj t backwards", _dyn(lambda t: _traj(t, t=np.arange(20)[::-1] / 30.0)), 3, r"do not increase"),
    Case("dynamics contacts missing", _dyn(_traj, lambda t: t / "none.csv"), 3, r"intervals file not found"),
    Case("dynamics contacts no columns", _dyn(_traj, lambda t: _csv(t, "a,b\n1,2\n")), 3, r"missing column"),
    Case(
        "dynamics config bad",
        lambda t: [*_dyn(_traj)(t), "--config", str(_yaml(t / "d.yaml", {"foot_mu": -1}))],
        3,
        r"foot_mu",
    ),
]

#: Bad rows of a contact intervals CSV (header limb,t_start,t_end).
BAD_INTERVAL_ROWS = [
    ("bad limb", "XX,0,1", r"limb 'XX'"),
    ("text time", "RF,a,1", r"must be numbers"),
    ("backwards", "RF,1.0,0.5", r"end after it starts"),
    ("NaN", "RF,nan,0.5", r"finite"),
    ("short row", "RF,0.1", r"must be numbers"),
]
for label, row, pattern in BAD_INTERVAL_ROWS:
    csv_file = lambda t, row=row: _csv(t, f"limb,t_start,t_end\n{row}\n")  # noqa: E731
    DYNAMICS_CASES.append(Case(f"dynamics contacts {label}", _dyn(_traj, csv_file), 3, pattern))

# --- run folders: stage and status -------------------------------------------------------------


def _broken_run(edit: Callable[[Path], None], command: str = "status") -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        run = tmp / "run"
        run.mkdir()
        _write(run / "run.json", '{"sources": {"clip": {"path": "%s", "sha256_16": "0"}}}' % (DEMO / "clip.mp4"))
        shutil.copyfile(ROOT / "fixtures" / "demo" / "run.yaml", run / "config.yaml")
        edit(run)
        return ["status", str(run)] if command == "status" else ["stage", "video", "--run", str(run)]

    return make


RUN_FOLDER_CASES = [
    Case("status of no run folder", lambda t: ["status", str(t)], 3, r"not a run folder"),
    Case("stage of no run folder", lambda t: ["stage", "video", "--run", str(t)], 3, r"not a run folder"),
    Case("stage unknown", lambda t: ["stage", "nonsense", "--run", str(t)], 3, r"valid stages: video"),
    Case("run --force unknown", _run(lambda t: DEMO / "clip.mp4", "--force", "nonsense"), 3, r"valid stages"),
    Case("status run.json not JSON", _broken_run(lambda r: _write(r / "run.json", "{oops")), 3, r"not a run record"),
    Case("status run.json no sources", _broken_run(lambda r: _write(r / "run.json", "{}")), 3, r"not a run record"),
    Case("status run.json a list", _broken_run(lambda r: _write(r / "run.json", "[1]")), 3, r"not a run record"),
    Case("status config broken", _broken_run(lambda r: _write(r / "config.yaml", "a: [")), 3, r"not valid YAML"),
    Case(
        "status clip gone",
        _broken_run(
            lambda r: _write(r / "run.json", '{"sources": {"clip": {"path": "/no/clip.mp4", "sha256_16": "0"}}}')
        ),
        3,
        r"clip file not found",
    ),
    Case(
        "stage run.json not JSON",
        _broken_run(lambda r: _write(r / "run.json", "{oops"), "stage"),
        3,
        r"not a run record",
    ),
]

# --- usage errors (typer/click: exit 2) --------------------------------------------------------

USAGE_CASES = [
    Case("unknown command", lambda t: ["climb"], 2, r"No such command"),
    Case("run without --out", lambda t: ["run", str(DEMO / "clip.mp4")], 2, r"Missing option '--out'"),
    Case("run without clip", lambda t: ["run", "--out", str(t / "r")], 2, r"Missing argument"),
    Case(
        "run unknown option", lambda t: ["run", str(DEMO / "clip.mp4"), "--out", str(t), "--fast"], 2, r"No such option"
    ),
    Case(
        "dynamics without --contacts",
        lambda t: ["dynamics", "x.npz", "--climber", "c.yaml", "--out", str(t)],
        2,
        r"Missing option '--contacts'",
    ),
]

CASES = [
    *CLIP_CASES,
    *OUT_CASES,
    *CONFIG_CASES,
    *WALL_CASES,
    *CLIMBER_CASES,
    *BOX_CASES,
    *ROUTE_CASES,
    *DYNAMICS_CASES,
    *RUN_FOLDER_CASES,
    *USAGE_CASES,
]


def test_the_suite_has_at_least_100_cases():
    assert len(CASES) >= 100 and len({c.name for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_bad_input_ends_with_its_code_and_a_clear_message(case: Case, tmp_path: Path, monkeypatch, capsys):
    argv = case.make(tmp_path)
    monkeypatch.setattr(sys, "argv", ["climbtime", *argv])
    with pytest.raises(SystemExit) as ended:
        main()
    err = capsys.readouterr().err
    assert ended.value.code == case.code, err
    assert "Traceback" not in err and "internal error" not in err, err
    import re

    assert re.search(case.message, " ".join(err.split())), err
