#!/usr/bin/env python3
"""A learnability ceiling (docs/learnability.md): how well the 62-value observation (alone, or
with the last k observations) predicts a teacher's keep/replan decisions on held-out seeds, and
what a classifier trained on them does as a trigger.

    python3 scripts/learnability.py --bin REPLAN --out DIR [--train N] [--test N] [...]

For every teacher (default: the hindsight oracle and the lookahead rungs belief=visible and
belief=tracked) it
1. writes `replan dataset` files on the training seeds (--train-seed ..) and the test seeds
   (--test-seed ..), map 16, default planners, one thread;
2. for every k in --ks trains an MLP on the concatenation of the last k+1 observations of the
   episode (current first, padded with the episode's first): k = 0 has exactly the DQN's shape
   62 -> 64 -> 64 -> 2 (ReLU), larger k only changes the input width. Inputs are standardised
   with the fit split's mean and std; Adam on cross-entropy (class-balanced with --balanced),
   minibatches, early stopping on the loss of a validation split made of whole training
   episodes (--val-frac of them), the best validation epoch kept. Everything is seeded
   (--np-seed), numpy runs on one thread;
3. reports test accuracy (with a 95 % bootstrap interval over test episodes), the majority-class
   baseline (the training set's majority class scored on the test set) and, where the dataset
   has branch values (the oracle), accuracy weighted by |keep_value - replan_value| (ties weigh
   0) beside the majority baseline weighted the same way;
4. for k = 0 writes the net as a replan DQN model (safetensors, the standardisation folded into
   the first layer, logits as Q-values, argmax 1 = replan), checks that numpy's float32 forward
   pass of that file gives the same decisions as the trained net on the test rows, runs
   `replan dataset --strategy dqn` with it on the test seeds and checks that replan's decisions
   equal numpy's argmax of the logits on the observations replan saw, then `replan eval
   --strategy time-based,TEACHER,dqn` on the test seeds for the success rates (Wilson 95 %).

Prints the Markdown table on stdout (and writes it to DIR/table.md, the numbers to
DIR/results.json). Dataset and eval outputs already in DIR are reused (they are deterministic;
the trigger's files carry the model's hash); --fresh recomputes them.
"""

import argparse
import csv
import hashlib
import json
import math
import os
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

# The tracked teacher as docs/learnability.md measured it (time-based branches).
TEACHERS = ["oracle", "lookahead:belief=visible", "lookahead:belief=tracked:continue=time-based"]
OBS_DIM = 62
HIDDEN = 64
Z95 = 1.959963984540054


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def slug(s):
    return s.replace(":", "_").replace("=", "-").replace(",", "_")


class Runner:
    def __init__(self, args):
        self.bin = args.bin
        self.threads = str(args.threads)
        self.map = str(args.map)
        self.fresh = args.fresh
        self.cpu = {}

    def run(self, tag, argv, out):
        """Runs replan unless `out` exists (and not --fresh); records wall seconds under tag."""
        if out.exists() and not self.fresh:
            log(f"  reuse {out}")
            return
        cmd = [self.bin, "--quiet", "--threads", self.threads, *argv, "--force"]
        log("  $ " + " ".join(cmd))
        t0 = time.time()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        self.cpu[tag] = round(time.time() - t0, 1)

    def dataset(self, strategy, seed, episodes, out, model=None, tracks=False):
        argv = ["dataset", "--map", self.map, "--strategy", strategy, "--seed", str(seed),
                "--episodes", str(episodes), "--out", str(out)]
        if model:
            argv += ["--model", str(model)]
        if tracks:
            argv += ["--track-features"]
        self.run(f"dataset {strategy} s{seed} n{episodes} ({out.parent.name})", argv, out)
        return load_dataset(out)

    def eval(self, strategies, seed, episodes, model, out):
        argv = ["eval", "--map", self.map, "--strategy", strategies, "--seed", str(seed),
                "--episodes", str(episodes), "--model", str(model), "--out", str(out)]
        self.run(f"eval {strategies} s{seed} n{episodes}", argv, out / "summary.csv")


def load_dataset(path):
    d = np.load(path)
    order = np.lexsort((d["decision"], d["seed"]))
    return {k: d[k][order] for k in d.files}


def episode_starts(seed):
    """Index of each row's episode start (rows sorted by seed, then decision)."""
    n = len(seed)
    new = np.ones(n, dtype=bool)
    new[1:] = seed[1:] != seed[:-1]
    return np.maximum.accumulate(np.where(new, np.arange(n), 0))


def with_history(obs, seed, k):
    """Rows [o_t, o_{t-1}, .., o_{t-k}] within each episode, padded with its first observation."""
    if k == 0:
        return obs.astype(np.float64)
    start = episode_starts(seed)
    idx = np.arange(len(seed))
    cols = [obs[np.maximum(idx - j, start)] for j in range(k + 1)]
    return np.concatenate(cols, axis=1).astype(np.float64)


# ---- the MLP (float64 training; exported as float32) -------------------------------------------

def init_params(rng, n_in):
    """PyTorch's nn.Linear default: U(-1/sqrt(in), 1/sqrt(in)) for weights and biases."""
    p = {}
    for name, (i, o) in {"0": (n_in, HIDDEN), "2": (HIDDEN, HIDDEN), "4": (HIDDEN, 2)}.items():
        b = 1.0 / math.sqrt(i)
        p[name + ".weight"] = rng.uniform(-b, b, size=(o, i))
        p[name + ".bias"] = rng.uniform(-b, b, size=o)
    return p


def forward(p, x):
    h1 = np.maximum(x @ p["0.weight"].T + p["0.bias"], 0.0)
    h2 = np.maximum(h1 @ p["2.weight"].T + p["2.bias"], 0.0)
    return h1, h2, h2 @ p["4.weight"].T + p["4.bias"]


def xent(logits, y, w):
    m = logits.max(axis=1, keepdims=True)
    lse = (m[:, 0] + np.log(np.exp(logits - m).sum(axis=1)))
    return float(np.sum(w * (lse - logits[np.arange(len(y)), y])) / np.sum(w))


def grads(p, x, y, w):
    h1, h2, z = forward(p, x)
    z = z - z.max(axis=1, keepdims=True)
    pr = np.exp(z)
    pr /= pr.sum(axis=1, keepdims=True)
    pr[np.arange(len(y)), y] -= 1.0
    dz = pr * (w / w.sum())[:, None]
    g = {"4.weight": dz.T @ h2, "4.bias": dz.sum(0)}
    d2 = (dz @ p["4.weight"]) * (h2 > 0)
    g["2.weight"], g["2.bias"] = d2.T @ h1, d2.sum(0)
    d1 = (d2 @ p["2.weight"]) * (h1 > 0)
    g["0.weight"], g["0.bias"] = d1.T @ x, d1.sum(0)
    return g


def train_mlp(x_fit, y_fit, x_val, y_val, args, rng):
    if args.balanced:
        freq = np.bincount(y_fit, minlength=2) / len(y_fit)
        cw = np.where(freq > 0, 0.5 / np.maximum(freq, 1e-12), 0.0)
    else:
        cw = np.ones(2)
    w_fit, w_val = cw[y_fit], cw[y_val]
    p = init_params(rng, x_fit.shape[1])
    m = {k: np.zeros_like(v) for k, v in p.items()}
    v = {k: np.zeros_like(v) for k, v in p.items()}
    b1, b2, eps, lr = 0.9, 0.999, 1e-8, args.lr
    best, best_p, best_epoch, t, bad = math.inf, None, 0, 0, 0
    for epoch in range(1, args.max_epochs + 1):
        perm = rng.permutation(len(y_fit))
        for s in range(0, len(perm), args.batch):
            b = perm[s:s + args.batch]
            g = grads(p, x_fit[b], y_fit[b], w_fit[b])
            t += 1
            for k in p:
                m[k] = b1 * m[k] + (1 - b1) * g[k]
                v[k] = b2 * v[k] + (1 - b2) * g[k] ** 2
                p[k] -= lr * (m[k] / (1 - b1 ** t)) / (np.sqrt(v[k] / (1 - b2 ** t)) + eps)
        loss = xent(forward(p, x_val)[2], y_val, w_val)
        if loss < best - 1e-6:
            best, best_p, best_epoch, bad = loss, {k: a.copy() for k, a in p.items()}, epoch, 0
        else:
            bad += 1
            if bad >= args.patience:
                break
    return best_p, {"best_epoch": best_epoch, "epochs": epoch, "val_loss": round(best, 4)}


# ---- export as a replan DQN model --------------------------------------------------------------

def fold_standardisation(p, mu, sd):
    """The same net on raw observations: W0' = W0 / sd, b0' = b0 - W0' mu (float32)."""
    q = {k: a.copy() for k, a in p.items()}
    q["0.weight"] = p["0.weight"] / sd[None, :]
    q["0.bias"] = p["0.bias"] - q["0.weight"] @ mu
    return {k: np.ascontiguousarray(a, dtype="<f4") for k, a in q.items()}


def write_safetensors(path, p32):
    tensors = {f"q_net.q_net.{k}": a for k, a in p32.items()}
    header, blobs, off = {}, [], 0
    for name in sorted(tensors):
        raw = tensors[name].tobytes()
        header[name] = {"dtype": "F32", "shape": list(tensors[name].shape),
                        "data_offsets": [off, off + len(raw)]}
        blobs.append(raw)
        off += len(raw)
    h = json.dumps(header, separators=(",", ":")).encode()
    h += b" " * (-len(h) % 8)
    tmp = path.with_suffix(".tmp")
    tmp.write_bytes(struct.pack("<Q", len(h)) + h + b"".join(blobs))
    tmp.replace(path)


def read_safetensors(path):
    raw = path.read_bytes()
    n = struct.unpack("<Q", raw[:8])[0]
    header = json.loads(raw[8:8 + n])
    data = raw[8 + n:]
    out = {}
    for name, meta in header.items():
        if name == "__metadata__":
            continue
        b, e = meta["data_offsets"]
        out[name.removeprefix("q_net.q_net.")] = np.frombuffer(data[b:e], dtype="<f4").reshape(
            meta["shape"])
    return out


def act32(p32, obs):
    """replan's greedy action in float32: replan iff Q(replan) > Q(keep)."""
    _, _, q = forward(p32, obs.astype(np.float32))
    return (q[:, 1] > q[:, 0]).astype(np.int64), q


# ---- statistics --------------------------------------------------------------------------------

def wilson(k, n):
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + Z95 ** 2 / n
    c = (p + Z95 ** 2 / (2 * n)) / d
    h = Z95 * math.sqrt(p * (1 - p) / n + Z95 ** 2 / (4 * n * n)) / d
    return (100 * max(0.0, c - h), 100 * min(1.0, c + h))


def sign_test(a, b):
    """Exact two-sided McNemar (sign) test on the discordant pairs a, b."""
    n = a + b
    if n == 0:
        return 1.0
    return min(1.0, 2 * sum(math.comb(n, i) for i in range(min(a, b) + 1)) / 2 ** n)


def episode_bootstrap(correct, seed, reps, rng):
    """95 % percentile interval of the accuracy, resampling whole test episodes."""
    _, ep = np.unique(seed, return_inverse=True)
    hits = np.bincount(ep, weights=correct.astype(np.float64))
    rows = np.bincount(ep).astype(np.float64)
    draws = rng.integers(0, len(rows), size=(reps, len(rows)))
    acc = hits[draws].sum(1) / rows[draws].sum(1)
    return float(np.percentile(acc, 2.5)), float(np.percentile(acc, 97.5))


def outcomes(folder):
    """strategy -> {seed: success} from an eval folder's episodes.csv."""
    res = {}
    with open(folder / "episodes.csv") as f:
        for r in csv.DictReader(f):
            res.setdefault(r["strategy"], {})[int(r["seed"])] = r["outcome"] == "success"
    return res


def pick(res, teacher):
    """The eval's row name of a strategy (the oracle is named with its continuation)."""
    for name in res:
        if name == teacher or name.startswith(teacher + ":"):
            return name
    raise KeyError(f"{teacher} not among {sorted(res)}")


# ---- one teacher -------------------------------------------------------------------------------

def study(teacher, args, runner, out):
    log(f"== {teacher}")
    tdir = out / slug(teacher)
    tdir.mkdir(parents=True, exist_ok=True)
    trk = "-trk" if args.track_features else ""
    tr = runner.dataset(teacher, args.train_seed, args.train,
                        tdir / f"train-s{args.train_seed}-n{args.train}{trk}.npz",
                        tracks=args.track_features)
    te = runner.dataset(teacher, args.test_seed, args.test,
                        tdir / f"test-s{args.test_seed}-n{args.test}{trk}.npz",
                        tracks=args.track_features)
    ytr, yte = tr["label"].astype(np.int64), te["label"].astype(np.int64)
    gap = np.abs(te["keep_value"] - te["replan_value"])
    has_values = bool(np.all(np.isfinite(gap)))
    majority = int(np.mean(ytr) >= 0.5)
    base = {
        "teacher": teacher,
        "train_episodes": int(len(np.unique(tr["seed"]))),
        "test_episodes": int(len(np.unique(te["seed"]))),
        "train_decisions": int(len(ytr)),
        "test_decisions": int(len(yte)),
        "train_replan_share": float(np.mean(ytr)),
        "test_replan_share": float(np.mean(yte)),
        "majority_class": majority,
        "majority_acc": float(np.mean(yte == majority)),
    }
    # Persistence: the teacher's own previous decision (the first of an episode: the majority).
    idx = np.arange(len(yte))
    start = episode_starts(te["seed"])
    prev = np.where(idx == start, majority, yte[np.maximum(idx - 1, 0)])
    base["persistence_acc"] = float(np.mean(prev == yte))
    if has_values:
        base["test_ties"] = float(np.mean(gap == 0))
        base["majority_wacc"] = float(np.sum(gap * (yte == majority)) / np.sum(gap))
        base["always_keep_wacc"] = float(np.sum(gap * (yte == 0)) / np.sum(gap))
        base["always_replan_wacc"] = float(np.sum(gap * (yte == 1)) / np.sum(gap))
        base["nontie_decisions"] = int(np.sum(gap > 0))
        base["nontie_majority_acc"] = float(np.mean((yte == majority)[gap > 0]))
    # Validation split: whole training episodes.
    rng = np.random.default_rng(args.np_seed)
    seeds = np.unique(tr["seed"])
    n_val = max(1, int(round(args.val_frac * len(seeds))))
    val_seeds = rng.permutation(seeds)[:n_val]
    is_val = np.isin(tr["seed"], val_seeds)
    rows = []
    variants = [(k, False) for k in args.ks]
    if args.track_features:
        variants += [(k, True) for k in args.ks]
    for k, with_tracks in variants:
        xtr = with_history(tr["obs"], tr["seed"], k)
        xte = with_history(te["obs"], te["seed"], k)
        if with_tracks:
            # the robot's own track summary of the current decision (docs/learnability.md)
            xtr = np.concatenate([xtr, tr["tracks"].astype(np.float64)], axis=1)
            xte = np.concatenate([xte, te["tracks"].astype(np.float64)], axis=1)
        mu = xtr[~is_val].mean(0)
        sd = xtr[~is_val].std(0)
        sd = np.where(sd > 1e-6, sd, 1.0)
        nz = lambda x: (x - mu) / sd  # noqa: E731
        krng = np.random.default_rng([args.np_seed, k] + ([1] if with_tracks else []))
        t0 = time.time()
        p, info = train_mlp(nz(xtr[~is_val]), ytr[~is_val], nz(xtr[is_val]), ytr[is_val],
                            args, krng)
        info["train_s"] = round(time.time() - t0, 1)
        pred = forward(p, nz(xte))[2].argmax(1)
        correct = pred == yte
        r = dict(base, k=k, tracks=with_tracks, **info)
        r["fit_decisions"], r["val_decisions"] = int((~is_val).sum()), int(is_val.sum())
        r["val_episodes"] = n_val
        r["train_acc"] = float(np.mean(forward(p, nz(xtr[~is_val]))[2].argmax(1) == ytr[~is_val]))
        r["acc"] = float(np.mean(correct))
        r["acc_ci"] = episode_bootstrap(correct, te["seed"], args.bootstrap,
                                        np.random.default_rng([args.np_seed, 7, k]))
        r["pred_replan_share"] = float(np.mean(pred))
        if has_values:
            r["wacc"] = float(np.sum(gap * correct) / np.sum(gap))
            r["nontie_acc"] = float(np.mean(correct[gap > 0]))
        log(f"  k={k}{' + tracks' if with_tracks else ''}: acc {r['acc']:.3f} "
            f"(majority {r['majority_acc']:.3f}), "
            f"epochs {info['epochs']} (best {info['best_epoch']}), {info['train_s']} s")
        if k == 0 and not with_tracks:
            r.update(as_trigger(teacher, p, mu, sd, pred, te, args, runner, tdir))
        rows.append(r)
    return rows


def as_trigger(teacher, p, mu, sd, pred, te, args, runner, tdir):
    model = tdir / "mlp-k0.safetensors"
    write_safetensors(model, fold_standardisation(p, mu, sd))
    p32 = read_safetensors(model)
    mine, _ = act32(p32, te["obs"])
    tag = hashlib.sha256(model.read_bytes()).hexdigest()[:10]
    r = {"model": str(model), "model_sha256_10": tag,
         "export_agree": float(np.mean(mine == pred)),
         "export_disagree": int(np.sum(mine != pred))}
    # replan's own decisions with the model, on the observations it met, against numpy's logits.
    dq = runner.dataset("dqn", args.test_seed, args.test,
                        tdir / f"dqn-{tag}-s{args.test_seed}-n{args.test}.npz", model=model)
    theirs, q = act32(p32, dq["obs"])
    r["replan_decisions"] = int(len(dq["label"]))
    r["replan_agree"] = float(np.mean(theirs == dq["label"]))
    r["replan_disagree"] = int(np.sum(theirs != dq["label"]))
    r["replan_min_margin"] = float(np.min(np.abs(q[:, 1] - q[:, 0])))
    r["trigger_replan_share"] = float(np.mean(dq["label"]))
    edir = tdir / f"eval-{tag}-s{args.test_seed}-n{args.test}"
    runner.eval(f"time-based,{teacher},dqn", args.test_seed, args.test, model, edir)
    res = outcomes(edir)
    for key, name in [("sr_cls", "dqn"), ("sr_teacher", pick(res, teacher)),
                      ("sr_time", "time-based")]:
        s = res[name]
        k, n = sum(s.values()), len(s)
        r[key] = {"successes": k, "episodes": n, "sr": 100 * k / n, "wilson": wilson(k, n)}
    cls, tea, tb = res["dqn"], res[pick(res, teacher)], res["time-based"]
    r["paired_cls_only"] = sum(cls[s] and not tea[s] for s in cls)
    r["paired_teacher_only"] = sum(tea[s] and not cls[s] for s in cls)
    r["paired_p"] = sign_test(r["paired_cls_only"], r["paired_teacher_only"])
    r["paired_cls_vs_time"] = [sum(cls[s] and not tb[s] for s in cls),
                               sum(tb[s] and not cls[s] for s in cls)]
    r["paired_cls_vs_time_p"] = sign_test(*r["paired_cls_vs_time"])
    r["paired_teacher_vs_time"] = [sum(tea[s] and not tb[s] for s in cls),
                                   sum(tb[s] and not tea[s] for s in cls)]
    r["paired_teacher_vs_time_p"] = sign_test(*r["paired_teacher_vs_time"])
    log(f"  SR: mlp {r['sr_cls']['sr']:.1f}, {teacher} {r['sr_teacher']['sr']:.1f}, "
        f"time-based {r['sr_time']['sr']:.1f}; replan agrees with numpy on "
        f"{r['replan_agree']:.4f} of {r['replan_decisions']} decisions")
    return r


# ---- output ------------------------------------------------------------------------------------

def fmt_sr(d):
    lo, hi = d["wilson"]
    return f"{d['sr']:.1f} [{lo:.1f}, {hi:.1f}]"


def markdown(rows, args):
    lines = [
        "| teacher | k | train dec. (ep.) | test dec. (ep.) | test replan share | majority "
        "| teacher's previous | test acc. [95 % CI] | weighted acc. (always keep, always replan) "
        "| MLP trigger SR [95 %] | teacher SR [95 %] | time-based SR [95 %] |",
        "|:--|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|",
    ]
    for r in rows:
        lo, hi = r["acc_ci"]
        w = (f"{100 * r['wacc']:.1f} (keep {100 * r['always_keep_wacc']:.1f}, replan "
             f"{100 * r['always_replan_wacc']:.1f})" if "wacc" in r else "–")
        sr = [fmt_sr(r[k]) if k in r else "–" for k in ("sr_cls", "sr_teacher", "sr_time")]
        lines.append(
            f"| {r['teacher']} | {r['k']}{' + tracks' if r.get('tracks') else ''} "
            f"| {r['train_decisions']} ({r['train_episodes']}) "
            f"| {r['test_decisions']} ({r['test_episodes']}) | {100 * r['test_replan_share']:.1f} "
            f"| {100 * r['majority_acc']:.1f} | {100 * r['persistence_acc']:.1f} "
            f"| {100 * r['acc']:.1f} [{100 * lo:.1f}, {100 * hi:.1f}] "
            f"| {w} | {sr[0]} | {sr[1]} | {sr[2]} |")
    lines.append("")
    last_train, last_test = args.train_seed + args.train - 1, args.test_seed + args.test - 1
    lines.append(
        f"Map {args.map}, dijkstra + dwa. Training seeds {args.train_seed}..{last_train} "
        f"({round(args.val_frac * 100)} % of the episodes held out for early stopping), test "
        f"seeds {args.test_seed}..{last_test}. Accuracies in %, the interval a percentile "
        f"bootstrap over test episodes; majority: the training set's majority class; teacher's "
        f"previous: the teacher's own previous decision in the episode (not an observation-only "
        f"predictor, a measure of how persistent the labels are); weighted: each decision weighs "
        f"|keep_value - replan_value| (ties 0). SR: success rate in % on the test seeds, Wilson "
        f"interval; the MLP trigger is the k = 0 net loaded as `--strategy dqn`.")
    extra = []
    for r in rows:
        if "nontie_acc" in r:
            extra.append(
                f"- {r['teacher']}, k = {r['k']}: {100 * r['test_ties']:.1f} % of the test "
                f"decisions are ties (keep_value = replan_value, label = the continuation's "
                f"choice); on the {r['nontie_decisions']} others the accuracy is "
                f"{100 * r['nontie_acc']:.1f} % (majority {100 * r['nontie_majority_acc']:.1f} %).")
    for r in rows:
        if "sr_cls" in r:
            extra.append(
                f"- {r['teacher']}: paired on the {r['sr_cls']['episodes']} test seeds, successes "
                f"MLP-only / teacher-only {r['paired_cls_only']} / {r['paired_teacher_only']} "
                f"(exact McNemar p = {r['paired_p']:.2g}), MLP-only / time-based-only "
                f"{r['paired_cls_vs_time'][0]} / {r['paired_cls_vs_time'][1]} "
                f"(p = {r['paired_cls_vs_time_p']:.2g}), teacher-only / time-based-only "
                f"{r['paired_teacher_vs_time'][0]} / {r['paired_teacher_vs_time'][1]} "
                f"(p = {r['paired_teacher_vs_time_p']:.2g}); the "
                f"trigger replans at {100 * r['trigger_replan_share']:.1f} % of its "
                f"{r['replan_decisions']} decisions (the teacher's labels: "
                f"{100 * r['test_replan_share']:.1f} %); replan's decisions equal numpy's argmax "
                f"of the logits on {r['replan_decisions'] - r['replan_disagree']} of "
                f"{r['replan_decisions']}.")
    return "\n".join(lines + [""] + extra) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", default="target/release/replan")
    ap.add_argument("--out", type=Path, default=Path("runs/learnability"))
    ap.add_argument("--train", type=int, default=200, help="training episodes per teacher")
    ap.add_argument("--test", type=int, default=100, help="test episodes per teacher")
    ap.add_argument("--train-seed", type=int, default=1000)
    ap.add_argument("--test-seed", type=int, default=2000)
    ap.add_argument("--teachers", default=",".join(TEACHERS),
                    help="labelling strategies, comma list (default: %(default)s)")
    ap.add_argument("--ks", default="0,3", help="history lengths, comma list; k = 0 is also "
                    "run as a trigger")
    ap.add_argument("--map", default="16")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--np-seed", type=int, default=0)
    ap.add_argument("--val-frac", type=float, default=0.2)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--max-epochs", type=int, default=200)
    ap.add_argument("--patience", type=int, default=20)
    ap.add_argument("--bootstrap", type=int, default=2000)
    ap.add_argument("--balanced", action="store_true", help="class-balanced cross-entropy")
    ap.add_argument("--fresh", action="store_true", help="recompute datasets and evals")
    ap.add_argument("--track-features", action="store_true",
                    help="also train on the observations plus the robot's own track summary "
                         "(`replan dataset --track-features`; k + tracks rows, no trigger)")
    args = ap.parse_args()
    args.ks = [int(k) for k in args.ks.split(",")]
    teachers = [t for t in args.teachers.split(",") if t]
    args.out.mkdir(parents=True, exist_ok=True)
    runner = Runner(args)
    t0 = time.time()
    rows = []
    for teacher in teachers:
        rows += study(teacher, args, runner, args.out)
    md = markdown(rows, args)
    (args.out / "table.md").write_text(md)
    (args.out / "results.json").write_text(json.dumps(
        {"args": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
         "numpy": np.__version__, "rows": rows, "replan_wall_s": runner.cpu,
         "wall_s": round(time.time() - t0, 1)}, indent=1) + "\n")
    print(md, end="")
    log(f"done in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
