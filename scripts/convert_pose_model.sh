#!/usr/bin/env bash
# Re-create pipeline/pose2d/models/*.onnx from the mediapipe==0.10.21 wheel, in a throw-away
# virtual environment under /tmp (tensorflow-cpu is large; it never enters .venv or requirements.txt).
# Usage: bash scripts/convert_pose_model.sh [OUT_DIR]   (default: pipeline/pose2d/models)
set -euo pipefail
OUT="${1:-pipeline/pose2d/models}"
WORK="${CONVERT_WORK:-/tmp/climbtime-convert-pose}"
[ -x "$WORK/venv/bin/python" ] || python3 -m venv "$WORK/venv"
"$WORK/venv/bin/pip" install -q tensorflow-cpu==2.22.0 tf2onnx==1.17.0 onnx==1.23.2 onnxruntime==1.32.0 numpy==2.4.6
"$WORK/venv/bin/pip" download -q mediapipe==0.10.21 --no-deps --only-binary=:all: \
    --python-version 3.11 --platform manylinux_2_28_x86_64 -d "$WORK/wheel"
WHEEL="$(ls "$WORK"/wheel/mediapipe-0.10.21-*.whl | head -n 1)"
"$WORK/venv/bin/python" scripts/convert_pose_model.py --wheel "$WHEEL" --out "$OUT"
echo "done; remove $WORK when no longer needed"
