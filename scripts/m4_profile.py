#!/usr/bin/env python3
"""Where one Cortex-M4 kernel's instructions go, by function (issue 23: "profile first").

    python3 scripts/m4_profile.py f32:solve_20                  the 30 costliest functions
    python3 scripts/m4_profile.py f32:solve_20 --callers sqrtf  and who calls functions whose
                                                                symbol contains "sqrtf" (with
                                                                the callee's instructions)

Runs the firmware's `insn-count` binary (build it first: `cd examples/firmware-m4 && cargo build
--bin insn-count --release`, as `arm_report.py` does) under QEMU's exec trace, as
`arm_report.py` counts kernels, and tallies every executed instruction of the chosen kernel
(`f32:` or `f64:` and a name of `kernels::NAMES`) by the ELF symbol that contains it. Symbols
are the mangled names (LTO inlines most of pose-core into a few of them).
"""
import bisect
import collections
import os
import re
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
import elf  # noqa: E402
from arm_report import M4_QEMU  # noqa: E402

BIN = ROOT / "examples" / "firmware-m4" / "target" / "thumbv7em-none-eabihf" / "release" / "insn-count"


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    want = sys.argv[1]
    callee = sys.argv[sys.argv.index("--callers") + 1] if "--callers" in sys.argv else None
    e = elf.Elf(BIN)
    syms = sorted((v & ~1, s, n) for n, v, s in e.symbols() if s > 0)
    addrs = [a for a, _, _ in syms]

    def name(pc):
        i = bisect.bisect_right(addrs, pc) - 1
        return syms[i][2] if i >= 0 and pc < syms[i][0] + syms[i][1] else "?"

    cmd = M4_QEMU + ["-kernel", str(BIN)]
    plain = subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=True).stdout
    order = [f"{m[1]}:{m[2]}" for m in re.finditer(r"^digest (\w+) (\w+) ", plain, re.M)]
    if want not in order:
        raise SystemExit(f"no kernel {want!r}; one of: {', '.join(order)}")
    index = order.index(want)
    begin, end = e.symbol("posekit_marker_begin"), e.symbol("posekit_marker_end")
    by_pc, callers, calls = collections.Counter(), collections.Counter(), collections.Counter()
    starts = {a for a, _, n in syms if callee and callee in n}
    st = {"k": -1, "on": False, "prev": None, "inside": False, "caller": "?"}
    pc_re = re.compile(rb"/([0-9a-f]{8})/")

    def reader(path):
        with open(path, "rb") as f:
            for line in f:
                m = pc_re.search(line)
                if not m:
                    continue
                pc = int(m[1], 16)
                if pc == begin:
                    st["k"] += 1
                    st["on"] = True
                elif pc == end:
                    st["on"] = False
                elif st["on"] and st["k"] == index:
                    by_pc[pc] += 1
                    if callee:
                        # Entering a matching function at its first instruction: the previous
                        # instruction is the caller's branch (returns into it land elsewhere).
                        if pc in starts and st["prev"] is not None:
                            st["caller"] = name(st["prev"])
                            calls[st["caller"]] += 1
                        if callee in name(pc):
                            callers[st["caller"]] += 1
                    st["prev"] = pc

    with tempfile.TemporaryDirectory() as d:
        fifo = os.path.join(d, "trace")
        os.mkfifo(fifo)
        t = threading.Thread(target=reader, args=(fifo,))
        t.start()
        subprocess.run(cmd[:1] + ["-singlestep", "-d", "exec,nochain", "-D", fifo] + cmd[1:],
                       capture_output=True, timeout=3600, check=True)
        t.join()
    by_fn = collections.Counter()
    for pc, c in by_pc.items():
        by_fn[name(pc)] += c
    total = sum(by_fn.values())
    print(f"{want}: {total} instructions (the markers included; arm_report.py subtracts the empty kernel's)")
    for n, c in by_fn.most_common(30):
        print(f"{c:9d} {100 * c / total:5.1f} %  {n}")
    if callee:
        print(f"\ncallers of *{callee}* (calls, and instructions spent inside it, by caller):")
        for n, c in callers.most_common(15):
            print(f"{calls[n]:7d} {c:9d}  {n}")


if __name__ == "__main__":
    main()
