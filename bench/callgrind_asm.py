#!/usr/bin/python3
"""callgrind_asm.py: a callgrind profile's counts per machine instruction of the functions whose name contains
a given text, printed beside their disassembly (objdump -d), for the functions callgrind_annotate only shows
by source line (the stage's kernels are inlined, so a line's count mixes many places).

    valgrind --tool=callgrind --dump-instr=yes [--branch-sim=yes] --callgrind-out-file=cg.out \\
        --toggle-collect='*measured_ticks*' build/release/bench/cep_ticks --drones 100000 --ticks 1
    /usr/bin/python3 bench/callgrind_asm.py cg.out 'scan_pair_avx2<' build/release/bench/cep_ticks [--min N]

Prints each instruction that ran at least N times (default 1) with its events (Ir; with --branch-sim also
Bc, Bcm, Bi, Bim: conditional branches, their mispredictions in callgrind's simple model, indirect ones),
then the function's totals. Costs of calls made from the function are not counted (they are the callee's).
Needs objdump (binutils).
"""
import argparse
import re
import subprocess
import sys


def parse(path, text):
    """{address: [event counts]} of the functions whose name contains text, and the event names."""
    costs = {}
    names = {}
    events = []
    inside = False
    addr = line = 0
    skip_next = False  # the line after calls= is the call's inclusive cost
    position = re.compile(r'^(c?fn)=\((\d+)\)(?: (.*))?$')

    def step(token, previous):
        if token == '*':
            return previous
        if token[0] == '+':
            return previous + int(token[1:], 0)
        if token[0] == '-':
            return previous - int(token[1:], 0)
        return int(token, 0)

    with open(path) as f:
        for raw in f:
            l = raw.rstrip('\n')
            if l.startswith('events:'):
                events = l.split()[1:]
                continue
            m = position.match(l)
            if m:
                if m.group(3):
                    names[m.group(2)] = m.group(3)
                if m.group(1) == 'fn':
                    inside = text in names.get(m.group(2), '')
                continue
            if l.startswith('calls='):
                skip_next = True
                continue
            if not l or l[0] not in '0123456789+-*':
                continue
            tokens = l.split()
            addr = step(tokens[0], addr)
            line = step(tokens[1], line)
            if skip_next:
                skip_next = False
                continue
            if inside:
                total = costs.setdefault(addr, [0] * len(events))
                for i, v in enumerate(tokens[2:]):
                    total[i] += int(v)
    return costs, events


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('profile')
    p.add_argument('function', help='text the function names contain')
    p.add_argument('binary')
    p.add_argument('--min', type=int, default=1, help='print instructions that ran at least this often')
    a = p.parse_args()
    costs, events = parse(a.profile, a.function)
    if 'Ir' not in events:
        sys.exit('callgrind_asm.py: %s has no Ir events (was it made by callgrind?)' % a.profile)
    if not costs:
        sys.exit("callgrind_asm.py: no function whose name contains '%s' has per-instruction counts in %s "
                 '(run callgrind with --dump-instr=yes)' % (a.function, a.profile))
    lo, hi = min(costs), max(costs)
    dis = subprocess.run(['objdump', '-d', '--no-show-raw-insn', '--start-address=%#x' % lo,
                          '--stop-address=%#x' % (hi + 16), a.binary], capture_output=True, text=True)
    if dis.returncode != 0:
        sys.exit('callgrind_asm.py: objdump failed on %s: %s' % (a.binary, dis.stderr.strip()))
    ir = events.index('Ir')
    print(' '.join('%12s' % e for e in events))
    for row in dis.stdout.splitlines():
        m = re.match(r'^\s+([0-9a-f]+):\s+(.*)$', row)
        if not m:
            continue
        c = costs.get(int(m.group(1), 16))
        if c and c[ir] >= a.min:
            print(' '.join('%12d' % v for v in c), ' ', row.strip()[:120])
    totals = [sum(c[i] for c in costs.values()) for i in range(len(events))]
    print('total', ' '.join('%s=%d' % (e, t) for e, t in zip(events, totals)))


if __name__ == '__main__':
    main()
