"""The conversion script's TFLite sparse-weight expansion (the part that needs no TensorFlow)."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

_SCRIPT = Path(__file__).parents[2] / "scripts" / "convert_pose_model.py"
_SPEC = importlib.util.spec_from_file_location("convert_pose_model", _SCRIPT)
convert = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(convert)


def _csr_tensor(dense: np.ndarray) -> tuple[SimpleNamespace, np.ndarray]:
    """A TFLite-like sparse tensor: leading dims DENSE, last dim SPARSE_CSR, float16 values."""
    rows = dense.reshape(-1, dense.shape[-1])
    segments, indices, values = [0], [], []
    for row in rows:
        nz = np.flatnonzero(row)
        indices += nz.tolist()
        values += row[nz].tolist()
        segments.append(len(indices))
    dims = [SimpleNamespace(format=0, denseSize=d) for d in dense.shape[:-1]]
    dims.append(SimpleNamespace(format=1, arraySegments=SimpleNamespace(values=segments),
                                arrayIndices=SimpleNamespace(values=indices)))  # fmt: skip
    sparsity = SimpleNamespace(traversalOrder=list(range(dense.ndim)), blockMap=None, dimMetadata=dims)
    tensor = SimpleNamespace(sparsity=sparsity, shape=list(dense.shape), type=1)
    return tensor, np.frombuffer(np.array(values, np.float16).tobytes(), np.uint8)


def test_sparse_to_dense_restores_the_weights():
    rng = np.random.default_rng(3)
    dense = rng.normal(size=(4, 1, 1, 6)).astype(np.float16)
    dense[rng.uniform(size=dense.shape) < 0.6] = 0
    tensor, data = _csr_tensor(dense)
    out = convert.sparse_to_dense(tensor, data)
    assert out.dtype == np.float16 and out.shape == dense.shape
    np.testing.assert_array_equal(out, dense)


def test_sparse_to_dense_rejects_block_sparsity():
    tensor, data = _csr_tensor(np.eye(3, dtype=np.float16))
    tensor.sparsity.blockMap = [0]
    with pytest.raises(NotImplementedError, match="block-sparse"):
        convert.sparse_to_dense(tensor, data)
