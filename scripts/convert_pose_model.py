"""Convert MediaPipe's BlazePose TFLite models to the ONNX files shipped in ``pipeline/pose2d/models``.

Run it in a THROW-AWAY environment (``scripts/convert_pose_model.sh`` makes one under /tmp): it
needs tensorflow-cpu, tf2onnx, onnx and onnxruntime, none of which except onnxruntime is a runtime
dependency of ClimbTime. The inputs are the two Apache-2.0 models inside the ``mediapipe==0.10.21``
wheel (later mediapipe releases no longer contain model files):

- ``mediapipe/modules/pose_detection/pose_detection.tflite`` (person detector, 224x224 input);
- ``mediapipe/modules/pose_landmark/pose_landmark_full.tflite`` (33+6 landmarks, 256x256 input).

The detector stores its weights as sparse constants expanded by ``DENSIFY`` ops, which tf2onnx
cannot convert; they are replaced by their dense values (taken from the TFLite interpreter) first.
Each converted model is then run next to its TFLite original on the same inputs and the largest
absolute difference of every output is printed; the script fails if it exceeds ``--tol``.

Usage::

    python scripts/convert_pose_model.py --wheel mediapipe-0.10.21-...whl --out pipeline/pose2d/models
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np

MODELS = {
    "pose_detection": "mediapipe/modules/pose_detection/pose_detection.tflite",
    "pose_landmark_full": "mediapipe/modules/pose_landmark/pose_landmark_full.tflite",
}
INPUT_RANGE = {"pose_detection": (-1.0, 1.0), "pose_landmark_full": (0.0, 1.0)}
# Outputs not shipped: the landmark model's 256x256 person-segmentation mask (unused by ClimbTime;
# dropping it prunes its decoder from the graph and saves run time).
DROP_OUTPUTS = {"pose_landmark_full": {"Identity_2"}, "pose_detection": set()}
DENSIFY = 124  # tflite BuiltinOperator.DENSIFY
OPSET = 13


def extract(wheel: Path, tmp: Path) -> dict[str, Path]:
    """Extract the two TFLite files of the wheel into ``tmp``; returns name -> path."""
    paths = {}
    with zipfile.ZipFile(wheel) as zf:
        for name, member in MODELS.items():
            target = tmp / f"{name}.tflite"
            target.write_bytes(zf.read(member))
            paths[name] = target
    return paths


DTYPES = {0: np.float32, 1: np.float16, 2: np.int32, 3: np.uint8, 9: np.int8}  # tflite TensorType


def sparse_to_dense(tensor, data: np.ndarray) -> np.ndarray:
    """Expand a TFLite sparse constant (dense and CSR dims, identity traversal) to a dense array.

    Follows the TFLite sparsity format: walking the dims in order, a DENSE dim of size d gives
    each parent d children; a SPARSE_CSR dim gives parent p the children
    ``array_indices[array_segments[p]:array_segments[p + 1]]``. The leaves, in walk order, are
    the stored values.
    """
    sp, shape = tensor.sparsity, [int(d) for d in tensor.shape]
    if (sp.blockMap is not None and len(sp.blockMap)) or list(sp.traversalOrder) != list(range(len(shape))):
        raise NotImplementedError("block-sparse or permuted TFLite sparsity is not supported")
    offsets = np.zeros(1, dtype=np.int64)
    for dim, meta in zip(shape, sp.dimMetadata, strict=True):
        if meta.format == 0:  # DENSE
            offsets = (offsets[:, None] * dim + np.arange(dim)[None, :]).ravel()
        else:  # SPARSE_CSR
            seg = np.asarray(meta.arraySegments.values, dtype=np.int64)
            idx = np.asarray(meta.arrayIndices.values, dtype=np.int64)
            parent = np.repeat(offsets, np.diff(seg))
            offsets = parent * dim + idx
    values = data.view(DTYPES[tensor.type])
    dense = np.zeros(int(np.prod(shape)), dtype=values.dtype)
    dense[offsets] = values
    return dense.reshape(shape)


def densify(src: Path, dst: Path) -> int:
    """Replace every DENSIFY op of ``src`` by a constant holding its dense output; returns the count."""
    from tensorflow.lite.tools import flatbuffer_utils as fu

    model = fu.read_model(str(src))
    codes = [max(c.builtinCode, c.deprecatedBuiltinCode) for c in model.operatorCodes]
    graph = model.subgraphs[0]
    dense_ops = [op for op in graph.operators if codes[op.opcodeIndex] == DENSIFY]
    for op in dense_ops:
        sparse = graph.tensors[op.inputs[0]]
        values = sparse_to_dense(sparse, np.asarray(model.buffers[sparse.buffer].data, dtype=np.uint8))
        buffer = type(model.buffers[0])()
        buffer.data = np.frombuffer(values.tobytes(), dtype=np.uint8)
        model.buffers.append(buffer)
        graph.tensors[op.outputs[0]].buffer = len(model.buffers) - 1
        sparse.buffer, sparse.sparsity = 0, None  # now unused; buffer 0 is TFLite's empty buffer
    graph.operators = [op for op in graph.operators if codes[op.opcodeIndex] != DENSIFY]
    fu.write_model(model, str(dst))
    return len(dense_ops)


def to_onnx(tflite: Path, onnx_path: Path, drop: set[str]) -> None:
    """Convert one TFLite model with tf2onnx (opset ``OPSET``), weights stored as float16.

    Outputs named in ``drop`` are removed and the nodes only they needed are pruned.
    """
    import onnx.utils
    import tf2onnx

    model_proto, _ = tf2onnx.convert.from_tflite(str(tflite), opset=OPSET)
    store_fp16(model_proto)
    inputs = [i.name for i in model_proto.graph.input]
    outputs = [o.name for o in model_proto.graph.output if o.name not in drop]
    model_proto = onnx.utils.Extractor(model_proto).extract_model(inputs, outputs)
    canonical_names(model_proto.graph)
    onnx_path.write_bytes(model_proto.SerializeToString())


def reorder_weight_casts(graph) -> None:
    """Move each Cast of a float16 weight to just before its first consumer (a canonical order)."""
    weights = {i.name for i in graph.initializer}
    casts = {n.output[0]: n for n in graph.node if n.op_type == "Cast" and n.input[0] in weights}
    ordered = []
    for node in graph.node:
        if node.op_type == "Cast" and node.input[0] in weights:
            continue
        ordered += [casts.pop(name) for name in node.input if name in casts]
        ordered.append(node)
    ordered += list(casts.values())
    copies = [type(n)() for n in ordered]
    for copy, node in zip(copies, ordered, strict=True):
        copy.CopyFrom(node)
    del graph.node[:]
    graph.node.extend(copies)


def canonical_names(graph) -> None:
    """Rename internal tensors and nodes by order of use (tf2onnx's names carry global counters).

    Makes two conversions of the same model byte-identical; graph inputs and outputs keep their
    names (the runtime looks outputs up by name).
    """
    keep = {v.name for v in graph.input} | {v.name for v in graph.output}
    reorder_weight_casts(graph)
    rename: dict[str, str] = {}
    for node in graph.node:
        for name in list(node.input) + list(node.output):
            if name and name not in keep and name not in rename:
                rename[name] = f"t{len(rename)}"
    for i, node in enumerate(graph.node):
        node.name = f"n{i}"
        node.input[:] = [rename.get(n, n) for n in node.input]
        node.output[:] = [rename.get(n, n) for n in node.output]
    inits = sorted(graph.initializer, key=lambda t: int(rename[t.name][1:]))
    for init in inits:
        init.name = rename[init.name]
    del graph.initializer[:]
    graph.initializer.extend(inits)
    del graph.value_info[:]


def store_fp16(model_proto) -> int:
    """Store each float32 weight that float16 holds exactly as float16 + a Cast back to float32.

    The TFLite weights are float16 (DEQUANTIZE-d at load); tf2onnx folds them to float32, which
    doubles the file. float16 -> float32 is exact, so the graph computes bit-identical values and
    onnxruntime folds the Casts when it loads the model. Returns the number of weights stored so.
    """
    from onnx import TensorProto, helper, numpy_helper

    graph, count = model_proto.graph, 0
    for init in list(graph.initializer):
        w = numpy_helper.to_array(init)
        if w.dtype != np.float32 or w.size < 64 or not np.array_equal(w.astype(np.float16), w):
            continue
        name = init.name
        init.CopyFrom(numpy_helper.from_array(w.astype(np.float16), name + "_fp16"))
        graph.node.insert(0, helper.make_node("Cast", [name + "_fp16"], [name], to=TensorProto.FLOAT))
        count += 1
    return count


def compare(tflite: Path, onnx_path: Path, lo_hi: tuple[float, float], n_inputs: int = 4) -> dict[str, float]:
    """Max |onnx - tflite| per output on random inputs in lo_hi, relative to max(1, max |tflite|).

    Landmark coordinates are in pixels of the 256-pixel crop and segmentation logits reach
    hundreds, so the difference is scaled by the output's magnitude (outputs within [-1, 1] are
    compared absolutely).
    """
    import onnxruntime as ort
    import tensorflow as tf

    interp = tf.lite.Interpreter(model_path=str(tflite))
    interp.allocate_tensors()
    (inp,) = interp.get_input_details()
    sess = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(0)
    diffs: dict[str, float] = {}
    for _ in range(n_inputs):
        x = rng.uniform(*lo_hi, size=inp["shape"]).astype(np.float32)
        interp.set_tensor(inp["index"], x)
        interp.invoke()
        got = dict(
            zip([o.name for o in sess.get_outputs()], sess.run(None, {sess.get_inputs()[0].name: x}), strict=True)
        )
        for det in [d for d in interp.get_output_details() if d["name"] in got]:
            ref = interp.get_tensor(det["index"])
            d = float(np.max(np.abs(ref - got[det["name"]])) / max(1.0, np.max(np.abs(ref))))
            diffs[det["name"]] = max(diffs.get(det["name"], 0.0), d)
    return diffs


def sha256(path: Path) -> str:
    """Hex SHA-256 of a file."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def main(argv: list[str] | None = None) -> int:
    """Convert, verify, and print a JSON summary; exit status 1 if a difference exceeds --tol."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wheel", type=Path, required=True, help="the mediapipe==0.10.21 wheel file")
    ap.add_argument("--out", type=Path, default=Path("pipeline/pose2d/models"))
    ap.add_argument("--tol", type=float, default=1e-3, help="max allowed relative |onnx - tflite|")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    summary: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        for name, tflite in extract(args.wheel, tmp).items():
            ready = tmp / f"{name}.dense.tflite"
            n_dense = densify(tflite, ready)
            onnx_path = args.out / f"{name}.onnx"
            to_onnx(ready, onnx_path, DROP_OUTPUTS[name])
            diffs = compare(tflite, onnx_path, INPUT_RANGE[name])
            summary[name] = {
                "source_sha256": sha256(tflite),
                "onnx_sha256": sha256(onnx_path),
                "onnx_bytes": onnx_path.stat().st_size,
                "densified_ops": n_dense,
                "max_rel_diff": diffs,
            }
    print(json.dumps(summary, indent=2))
    worst = max(d for s in summary.values() for d in s["max_rel_diff"].values())
    print(f"max |onnx - tflite| over all outputs: {worst:.3g} (tol {args.tol:g})")
    return 0 if worst <= args.tol else 1


if __name__ == "__main__":
    sys.exit(main())
