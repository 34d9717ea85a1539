"""Counts the instructions one call of a function executes, by single-stepping it in gdb.

valgrind cannot run AVX-512, so the hardware rounding back-end's instruction counts come from
here. Used by `count_ring_instructions.sh`; by hand:

    TRACE_FUNC=<hex address from nm> TRACE_SKIP=3 gdb -batch -x bench/gdb_count.py --args BIN ARGS

TRACE_SKIP calls are let through first (warm-up); the trace of the next one (address and
instruction per line, then `TOTAL n`) goes to TRACE_OUT (default /tmp/trace.txt). Calls made
from the function are stepped into and counted too.
"""

import os

import gdb

func = int(os.environ["TRACE_FUNC"], 16)
skip = int(os.environ.get("TRACE_SKIP", "2"))
out = open(os.environ.get("TRACE_OUT", "/tmp/trace.txt"), "w")
gdb.execute("set pagination off")
gdb.execute("starti", to_string=True)
# The binary is position-independent: find its load address.
exe = gdb.current_progspace().filename
base = None
for line in gdb.execute("info proc mappings", to_string=True).splitlines():
    p = line.split()
    if len(p) >= 5 and p[-1] == exe:
        base = int(p[0], 16)
        break
gdb.execute(f"break *{base + func:#x}", to_string=True)
for _ in range(skip + 1):
    gdb.execute("continue", to_string=True)
sp0 = int(gdb.parse_and_eval("$sp"))
n = 0
while n < 1_000_000:
    frame = gdb.selected_frame()
    pc = int(gdb.parse_and_eval("$pc"))
    insn = frame.architecture().disassemble(pc)[0]["asm"]
    out.write(f"{pc - base:#x} {insn}\n")
    n += 1
    gdb.execute("stepi", to_string=True)
    # Done when a `ret` has left the function's frame.
    if insn.startswith("ret") and int(gdb.parse_and_eval("$sp")) > sp0:
        break
out.write(f"TOTAL {n}\n")
out.close()
gdb.execute("kill", to_string=True)
