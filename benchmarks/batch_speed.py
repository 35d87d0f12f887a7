"""Batch evaluation's speed-up: the speech benchmark's default run (14 commands x 3 voices x 6
levels, 252 utterances; not --full) decoded by one worker, in this process, then by two
(local processes, or Ray tasks with --ray), side by side in one run (issue 15 part 5).

It prints both wall times and the speed-up, and checks that the two runs' tables are byte
for byte the same, as are their outcomes (every hypothesis and reading; only the decoding
times may differ). Exit status 1 when they differ, or when two workers are less than 1.8x
faster on a machine of 2 cores or more: the work is 42 independent items, so only starting
the workers (about 1 s: imports, the recogniser) and the busier shard's extra share stand
between two workers and 2x. A loaded machine makes the figure mean nothing: the load
average is printed before and after, and the CPU seconds other processes took during each
leg (from /proc/stat, less this run's own).

    .venv/bin/python benchmarks/batch_speed.py [--commands N] [--workers N] [--ray ADDRESS]
    virbot eval batch-speed [the same options]
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import io
import os
import resource
import sys
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from types import ModuleType

from virbot_vr.core.files import png_path
from virbot_vr.language.understanding import load_language
from virbot_vr.viewer.plots import Bar, FigureGroup, figures

GOAL = 1.8
"""Two workers against one, on 2 cores."""
SPEECH = Path(__file__).resolve().parent / "speech_eval.py"


def _speech_eval() -> ModuleType:
    """benchmarks/speech_eval.py as `virbot eval` loads it (benchmarks/ is not a package)."""
    name = "virbot_benchmark_speech_eval"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, SPEECH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # its dataclasses look it up; workers find it by its file
    spec.loader.exec_module(module)
    return module


def _tables(speech: ModuleType, outcomes: Sequence) -> str:
    """What the speech benchmark prints of its outcomes: by SNR, then by kind."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        speech.print_table({speech.snr_label(k): r for k, r in speech.tally(outcomes, lambda o: o.snr).items()})
        speech.print_table(dict(speech.tally(outcomes, lambda o: o.command.kind)), "kind (all SNRs)")
    return out.getvalue()


def _load() -> str:
    return "load average " + " ".join(f"{x:.2f}" for x in os.getloadavg())


def _cpu_seconds() -> tuple[float, float] | None:
    """The machine's busy CPU seconds so far (Linux's /proc/stat), and this process's own
    with its finished children's: their difference over a run is what others took."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            fields = [int(v) for v in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    busy = sum(fields) - fields[3] - fields[4]  # all but idle and iowait
    own = sum(getattr(resource.getrusage(who), t) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
              for t in ("ru_utime", "ru_stime"))
    return busy / os.sysconf("SC_CLK_TCK"), own


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--commands", type=int, default=14, help="how many commands (default 14, the speech default)")
    ap.add_argument("--workers", type=int, default=2, help="the workers to set against one (default 2)")
    ap.add_argument("--ray", metavar="ADDRESS", help="run them as Ray tasks (local: a fresh cluster here; auto)")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the two times and the speed-up")
    args = ap.parse_args(argv)
    speech = _speech_eval()
    language = load_language()
    corpus = speech.make_corpus(language, args.commands, args.seed)
    voices, snrs = speech.SMALL_VOICES, speech.SMALL_SNRS
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    print(f"batch speed: the speech benchmark's default run, {len(corpus)} commands x {len(voices)} voices x "
          f"{len(snrs)} levels = {len(corpus) * len(voices) * len(snrs)} utterances, seed {args.seed}; "
          f"{cores} cores, {_load()}", flush=True)
    walls, tables, outcomes = [], [], []
    for workers, ray in ((1, None), (args.workers, args.ray)):
        t0, cpu0 = time.perf_counter(), _cpu_seconds()
        got = speech.run(corpus, voices, snrs, args.seed, workers, ray=ray)
        walls.append(time.perf_counter() - t0)
        cpu1 = _cpu_seconds()
        tables.append(_tables(speech, got))
        outcomes.append([replace(o, decode_s=0.0, nbest_s=0.0) for o in got])  # the times alone may differ
        what = "in this process" if workers == 1 else "Ray tasks" if ray else "local processes (spawn)"
        others = ""
        if cpu0 is not None and cpu1 is not None:
            own = cpu1[1] - cpu0[1]
            others = (f"; CPU: this run {own:.0f} s, other processes {max(0.0, cpu1[0] - cpu0[0] - own):.0f} s"
                      + (" (Ray's workers among them)" if ray else ""))
        print(f"{workers} worker{'s' if workers > 1 else ''} ({what}): {walls[-1]:.1f} s{others}", flush=True)
    speed_up = walls[0] / walls[1]
    same = tables[0] == tables[1]
    print(f"speed-up {speed_up:.2f}x with {args.workers} workers (goal >= {GOAL}x on 2 cores: "
          + ("not judged, fewer than 2 cores" if cores < 2 else "met" if speed_up >= GOAL else "MISSED") + "); "
          f"tables {'byte-identical' if same else 'DIFFER'}, outcomes "
          f"{'identical' if outcomes[0] == outcomes[1] else 'DIFFER'} (decoding times aside); {_load()}")
    if args.plot:
        times = FigureGroup("wall time", [Bar(f"{w} worker{'s' * (w > 1)}", t, " s", text=f"{t:.1f} s")
                                          for w, t in zip((1, args.workers), walls)])
        gain = FigureGroup("speed-up", [Bar(f"{args.workers} workers", speed_up, "x", GOAL, text=f"{speed_up:.2f}x")])
        print(f"plot: {figures('batch speed: the speech benchmark in shards', [times, gain], args.plot, 2)}")
    print(tables[0], end="")
    if not same:
        print(f"with {args.workers} workers:\n{tables[1]}", end="")
    return 0 if same and outcomes[0] == outcomes[1] and (cores < 2 or speed_up >= GOAL) else 1


if __name__ == "__main__":
    raise SystemExit(main())
