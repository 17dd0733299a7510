"""`replan export`: the ONNX file passes onnx's checker and onnxruntime computes our policy.

For the paper's pretrained SB3 model (16 pillars; skipped with one line when the shared data is
absent) and for a history model (k = 3, random weights written here as our safetensors), record
the DQN's own decisions with `replan dataset --strategy dqn`, stack each episode's
observations as the model reads them (docs/onnx.md), and check that onnxruntime's argmax
equals every recorded decision and that its Q-values equal a NumPy float32 forward pass of the
same weights within 1e-5. The SB3 model's Q-values are also checked against the original
PyTorch outputs the shared data holds (expected-q-values.json).
"""

import hashlib
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import pytest
from onnx import numpy_helper

from conftest import REPO, replan_binary

OBS = 62
TOL = 1e-5
MIN_DECISIONS = 1000


def shared_dir() -> Path:
    return Path(os.environ.get("REPLAN_SHARED", REPO.parent / "shared"))


def run(*args):
    out = subprocess.run([str(replan_binary()), "--quiet", *args], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out


def export(model: Path, out: Path) -> onnx.ModelProto:
    run("export", "--model", str(model), "--out", str(out))
    m = onnx.load(str(out))
    onnx.checker.check_model(m, full_check=True)
    return m


def record(model: Path, out: Path, episodes: int):
    """The DQN's decisions on map 16: observations, actions, episode seeds, in order."""
    run("dataset", "--map", "16", "--strategy", "dqn", "--model", str(model),
        "--episodes", str(episodes), "--seed", "0", "--out", str(out))
    d = np.load(out)
    assert d["obs"].dtype == np.float32 and d["obs"].shape[1] == OBS
    assert len(d["obs"]) >= MIN_DECISIONS, len(d["obs"])
    return d["obs"], d["label"].astype(np.int64), d["seed"], d["decision"]


def stack(obs, seeds, decisions, k):
    """Row t = [o_t, o_(t-1), .., o_(t-k)] of its episode, padded with the episode's first."""
    rows = np.empty((len(obs), OBS * (k + 1)), dtype=np.float32)
    start = 0
    for t in range(len(obs)):
        if seeds[t] != seeds[start]:
            start = t
        assert decisions[t] == t - start, "decisions of an episode are recorded in order"
        for j in range(k + 1):
            rows[t, OBS * j:OBS * (j + 1)] = obs[max(t - j, start)]
    return rows


def layers(m: onnx.ModelProto):
    """(weight [out, in], bias) per Gemm, in order, from the graph's initializers."""
    init = {t.name: numpy_helper.to_array(t) for t in m.graph.initializer}
    gemms = [n for n in m.graph.node if n.op_type == "Gemm"]
    return [(init[n.input[1]], init[n.input[2]]) for n in gemms]


def numpy_q(params, x):
    h = x.astype(np.float32)
    for i, (w, b) in enumerate(params):
        h = h @ w.T + b
        if i + 1 < len(params):
            h = np.maximum(h, np.float32(0))
    return h


def onnx_q(path: Path, x):
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    (q,) = sess.run(["q"], {"obs": x})
    return q


def check_graph(m: onnx.ModelProto, in_dim: int, k: int, source: str):
    assert [i.name for i in m.graph.input] == ["obs"]
    assert [o.name for o in m.graph.output] == ["q"]
    def dims(v):
        return [d.dim_param or d.dim_value for d in v.type.tensor_type.shape.dim]

    assert dims(m.graph.input[0]) == ["N", in_dim]
    assert dims(m.graph.output[0]) == ["N", 2]
    meta = {p.key: p.value for p in m.metadata_props}
    assert meta["history"] == str(k) and meta["obs_dim"] == "62"
    assert meta["source_file"] == Path(source).name
    assert meta["source_sha256"] == hashlib.sha256(Path(source).read_bytes()).hexdigest()
    assert meta["producer"].startswith("replan ")


def check_policy(model: Path, onnx_path: Path, data: Path, k: int, episodes: int):
    m = export(model, onnx_path)
    check_graph(m, OBS * (k + 1), k, str(model))
    obs, label, seeds, decisions = record(model, data, episodes)
    x = stack(obs, seeds, decisions, k)
    q = onnx_q(onnx_path, x)
    assert q.shape == (len(x), 2) and q.dtype == np.float32
    action = (q[:, 1] > q[:, 0]).astype(np.int64)  # a tie keeps, as replan does
    assert np.array_equal(action, label), f"{np.sum(action != label)} decisions differ"
    assert 0 < label.sum() < len(label), "both actions occur"
    np.testing.assert_allclose(q, numpy_q(layers(m), x), rtol=0, atol=TOL)
    return m


def test_pretrained_sb3_model(tmp_path):
    rel = "DijkstraxDWA/16pillar.zip"
    zip_path = shared_dir() / "when2replan" / "trained_model" / rel
    if not zip_path.is_file():
        pytest.skip(f"shared data absent: {zip_path} (set REPLAN_SHARED)")
    m = check_policy(zip_path, tmp_path / "p.onnx", tmp_path / "d.npz", k=0, episodes=30)
    # The original's own PyTorch outputs (rounded to 6 decimals) on three fixed inputs.
    expected = json.loads((shared_dir() / "when2replan" / "expected-q-values.json").read_text())
    ks = np.arange(OBS, dtype=np.float64)
    inputs = {
        "zeros": np.zeros(OBS),
        "sin": 3.0 * np.sin(0.37 * ks),
        "ramp": (ks - 31) / 10,
    }
    x = np.stack([inputs[n] for n in inputs]).astype(np.float32)
    q = onnx_q(tmp_path / "p.onnx", x)
    want = np.array([expected["q_values"][rel][n] for n in inputs], dtype=np.float32)
    np.testing.assert_allclose(q, want, rtol=0, atol=TOL)
    assert len(m.graph.initializer) == 6


def write_safetensors(path: Path, tensors: dict):
    """NumPy arrays as a safetensors file (8-byte header length, JSON header, f32 data)."""
    header, blobs, offset = {}, [], 0
    for name in sorted(tensors):
        a = np.ascontiguousarray(tensors[name], dtype="<f4")
        header[name] = {"dtype": "F32", "shape": list(a.shape),
                        "data_offsets": [offset, offset + a.nbytes]}
        blobs.append(a.tobytes())
        offset += a.nbytes
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    path.write_bytes(len(text).to_bytes(8, "little") + text + b"".join(blobs))


def test_history_model(tmp_path):
    k, dims = 3, [OBS * 4, 64, 64, 2]
    rng = np.random.default_rng(5)
    tensors = {}
    for prefix in ("q_net.q_net", "q_net_target.q_net"):
        for i, (n_in, n_out) in enumerate(zip(dims[:-1], dims[1:])):
            bound = 1.0 / np.sqrt(n_in)  # PyTorch's default Linear init range
            tensors[f"{prefix}.{2 * i}.weight"] = rng.uniform(-bound, bound, (n_out, n_in))
            tensors[f"{prefix}.{2 * i}.bias"] = rng.uniform(-bound, bound, n_out)
    model = tmp_path / "model.safetensors"
    write_safetensors(model, tensors)
    m = check_policy(model, tmp_path / "h.onnx", tmp_path / "d.npz", k=k, episodes=20)
    # The initializers are the weights written above, bit for bit.
    for i, (w, b) in enumerate(layers(m)):
        assert np.array_equal(w, tensors[f"q_net.q_net.{2 * i}.weight"].astype(np.float32))
        assert np.array_equal(b, tensors[f"q_net.q_net.{2 * i}.bias"].astype(np.float32))


def test_bad_model_is_one_line_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.safetensors"
    write_safetensors(bad, {"q_net.q_net.0.weight": np.zeros((8, 100)),
                            "q_net.q_net.0.bias": np.zeros(8),
                            "q_net.q_net.2.weight": np.zeros((2, 8)),
                            "q_net.q_net.2.bias": np.zeros(2)})
    out = subprocess.run([str(replan_binary()), "export", "--model", str(bad),
                          "--out", str(tmp_path / "x.onnx")], capture_output=True, text=True)
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1 and "--model" in out.stderr, out.stderr
    assert not (tmp_path / "x.onnx").exists()
