#!/usr/bin/env python3
"""Loads that may wait for stores they overlap: failed store-to-load forwarding in hot code.

Usage:
    perf record -o perf.data target/release/dustsim bench --case en15051-pellets --threads 1
    docs/tools/forwarding.py perf.data target/release/dustsim [N]

For the functions that hold the N (default 400) most sampled instructions of the binary in
`perf.data`, reads the disassembly and flags each load that overlaps earlier stores to the same
base and index registers (unchanged since, no unconditional jump between) but lies inside no
single one of them: such a load cannot be forwarded from the store buffer and waits for the
stores to reach the cache (some 20 cycles on the AMD Zen cores). Prints, hottest first, the
share of all samples on the four instructions after each such load, the load, and the stores.

A heuristic, not a proof: the widths are read from the mnemonics and registers, loop-carried
stores (in the iteration before) are not seen, and a load whose stores retired long before is
flagged all the same; a flagged load with samples after it is the one to read. Needs perf,
objdump, nm and python3 (docs/performance.md, "A stall in the drift").
"""

import bisect
import collections
import os
import re
import subprocess
import sys

MEM = re.compile(r"(-?0x[0-9a-f]+)?\((%\w+)(?:,(%\w+),(\d))?\)")
EIGHT_BYTES = {"vmovsd", "movsd", "vmovq", "movq", "vmovhpd", "vmovlpd", "vmovhps", "vmovlps",
               "vmovddup", "vbroadcastsd"}


def run(*args):
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit("%s failed: %s" % (args[0], done.stderr.strip()[:500]))
    return done.stdout


def width(mnemonic, operands):
    """Bytes moved by the memory operand (from the mnemonic and the register operands)."""
    if mnemonic in EIGHT_BYTES or re.fullmatch(r"v?\w+sd", mnemonic):
        return 8
    if mnemonic.startswith(("vinsertf128", "vinsertf32x4", "vinsertf64x2", "vbroadcastf128")):
        return 16
    registers = re.findall(r"%([xyz]mm\d+|r\w+|e\w+)", MEM.sub("", operands))
    for r in registers:
        if r.startswith("zmm"):
            return 64
        if r.startswith("ymm"):
            return 32
        if r.startswith("xmm"):
            return 16
    for r in registers:
        if r.startswith("e"):
            return 4
    return 8


def offset_of(text):
    if not text:
        return 0
    return -int(text[1:], 16) if text.startswith("-") else int(text, 16)


def flagged_loads(binary, start, end):
    """(address, instruction, [(store address, offset, width)]) for one function."""
    found = []
    recent = []  # ((base, index, scale), offset, width, address) of the latest stores
    for line in run("objdump", "-d", "--no-show-raw-insn", "--start-address=%#x" % start,
                    "--stop-address=%#x" % end, binary).split("\n"):
        m = re.match(r"\s+([0-9a-f]+):\s+(\S+)\s*(.*)", line)
        if not m:
            continue
        address, mnemonic = int(m.group(1), 16), m.group(2)
        operands = m.group(3).split("#")[0].split("<")[0].strip()
        if mnemonic in ("jmp", "call", "ret"):
            recent = []
            continue
        destination = operands.split(",")[-1].strip()
        mem = MEM.search(operands)
        if mem and not mnemonic.startswith("lea"):
            key, off = mem.group(2, 3, 4), offset_of(mem.group(1))
            w = width(mnemonic, operands)
            if MEM.fullmatch(destination) and mnemonic.startswith(("mov", "vmov")):
                recent = (recent + [(key, off, w, address)])[-40:]
            else:
                overlapping = [s for s in recent
                               if s[0] == key and s[1] < off + w and off < s[1] + s[2]]
                if overlapping and not any(s[1] <= off and off + w <= s[1] + s[2]
                                           for s in overlapping):
                    found.append((address, "%s %s" % (mnemonic, operands),
                                  [(hex(s[3]), s[1], s[2]) for s in overlapping]))
        if destination.startswith("%"):
            recent = [s for s in recent if destination not in s[0][:2]]
    return found


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    data, binary = sys.argv[1], sys.argv[2]
    for path in (data, binary):
        if not os.path.isfile(path):
            sys.exit("%s: no such file (usage: forwarding.py PERF_DATA BINARY [N])" % path)
    hottest = int(sys.argv[3]) if len(sys.argv) > 3 else 400
    maps = [l for l in run("perf", "script", "-i", data, "--show-mmap-events").split("\n")
            if "MMAP" in l and "r-xp" in l and l.rstrip().endswith(binary.split("/")[-1])]
    if not maps:
        sys.exit("no executable mapping of %s in %s" % (binary, data))
    base, file_offset = (int(x, 16) for x in re.search(
        r"\[(0x[0-9a-f]+)\(0x[0-9a-f]+\) @ (0x[0-9a-f]+)", maps[0]).groups())
    # The text segment's virtual address less its file offset.
    segment = [l.split() for l in run("readelf", "-lW", binary).split("\n")
               if l.strip().startswith("LOAD") and " R E " in l][0]
    shift = int(segment[2], 16) - int(segment[1], 16)
    ips = run("perf", "script", "-G", "-i", data, "-F", "ip").split()
    samples = collections.Counter(int(ip, 16) - base + file_offset + shift for ip in ips)
    functions = sorted((int(p[0], 16), p[2]) for p in
                       (l.split() for l in run("nm", "-n", binary).split("\n"))
                       if len(p) >= 3 and p[1] in "tT")
    starts = [s for s, _ in functions]
    seen, rows = set(), []
    for address, _ in samples.most_common(hottest):
        i = bisect.bisect_right(starts, address) - 1
        if i < 0 or i + 1 >= len(functions) or functions[i][0] in seen:
            continue
        seen.add(functions[i][0])
        for load, text, stores in flagged_loads(binary, functions[i][0], functions[i + 1][0]):
            after = run("objdump", "-d", "--no-show-raw-insn", "--start-address=%#x" % load,
                        "--stop-address=%#x" % (load + 48), binary)
            following = [int(a, 16) for a in re.findall(r"^\s+([0-9a-f]+):", after, re.M)][:4]
            share = sum(samples.get(a, 0) for a in following) / len(ips)
            rows.append((share, load, functions[i][1], text, stores))
    for share, load, name, text, stores in sorted(rows, reverse=True):
        print("%6.2f %%  %#x  %s\n          %s <- stores %s" % (100 * share, load, name[:60],
                                                               text, stores))


if __name__ == "__main__":
    main()
