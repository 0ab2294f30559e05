#!/bin/bash
# Where lavapipe's time goes in the passes' JIT code, by storage binding. Runs
# `restir ARGS` (default: --frames 40 --unbiased), samples it with perf for 8 s once the
# pipelines exist, dumps the JIT code with gdb (its mappings are anonymous, so perf has no
# symbols for them), disassembles it and sums the samples that fall in Mesa 22.3's
# per-lane storage-buffer loops (`emit_load_mem` / `emit_store_mem`: `cmp $0x8` back edges
# around a read of a buffer pointer at an offset of the JIT context). Each loop is named
# by that offset: storage binding k (in group and binding order, textures and uniforms not
# counted; read from the resource table) sits at 0x7f00 + 16 k in Mesa 22.3. Needs perf,
# gdb and objdump; writes target/profile/. Usage: scripts/profile_lavapipe.sh [restir args]
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp/xdg}
mkdir -p "$XDG_RUNTIME_DIR"
for t in perf gdb objdump; do command -v $t >/dev/null || { echo "needs $t" >&2; exit 2; }; done
out=target/profile
rm -rf $out && mkdir -p $out
cargo build --release -q
args=("$@")
[ ${#args[@]} -eq 0 ] && args=(--frames 40 --unbiased)
./target/release/restir "${args[@]}" --backend gpu --out $out/render >$out/log 2>&1 &
pid=$!
sleep 12
perf record -q -p $pid -o $out/perf.data -- sleep 8 2>/dev/null
grep -E 'r-xp 00000000 00:00 0 *$' /proc/$pid/maps >$out/maps
cmds=()
while read -r range _; do
    cmds+=(-ex "dump binary memory $out/${range%-*}.bin 0x${range%-*} 0x${range#*-}")
done <$out/maps
gdb -p $pid -batch "${cmds[@]}" >$out/gdb.log 2>&1 || true
kill $pid 2>/dev/null || true
for f in $out/*.bin; do
    b=$(basename $f .bin)
    objdump -D -b binary -m i386:x86-64 --adjust-vma=0x$b $f >$out/$b.asm
done
perf script -i $out/perf.data -F ip 2>/dev/null | sort | uniq -c >$out/ips.txt
python3 - "$out" <<'PY'
import collections, glob, re, sys
out = sys.argv[1]
# Storage bindings in lavapipe's order, from the resource table's rows.
rows = re.findall(r'row!\("(\w+)", (\d+), (\d+), (\w+),', open("crates/frame/src/resources.rs").read())
storage = [n for n, g, b, a in sorted(rows, key=lambda r: (int(r[1]), int(r[2]))) if a in ("Read", "ReadWrite")]
def binding(offset):
    k = (int(offset, 16) - 0x7f00) // 16
    return storage[k] if 0 <= k < len(storage) else f"context offset 0x{offset}"
count = {int(ip, 16): int(c) for c, ip in (l.split() for l in open(f"{out}/ips.txt"))}
total = sum(count.values())
lines = []
for f in sorted(glob.glob(f"{out}/*.asm")):
    for l in open(f):
        m = re.match(r"\s*([0-9a-f]+):\s+(?:[0-9a-f]{2} )+\s*(.*)", l)
        if m:
            lines.append((int(m.group(1), 16), m.group(2).strip()))
at = {a: i for i, (a, _) in enumerate(lines)}
jit = sum(count.get(a, 0) for a, _ in lines)
by = collections.Counter()
for i, (a, ins) in enumerate(lines):
    m = re.match(r"jmp\s+0x([0-9a-f]+)", ins)
    if not m or int(m.group(1), 16) >= a or int(m.group(1), 16) not in at:
        continue
    body = lines[at[int(m.group(1), 16)]:i + 1]
    text = " | ".join(b for _, b in body)
    if "cmp    $0x8" not in text or len(body) > 200:
        continue
    offs = sorted(set(re.findall(r"mov\s+0x(7f[0-9a-f]{2}|8[0-9a-f]{3})\(%r\w+\),%r", text)))
    name = ", ".join(sorted(set(binding(o) for o in offs))) or "binding not found"
    by[name] += sum(count.get(a2, 0) for a2, _ in body)
print(f"{total} samples, {jit} in JIT code ({100 * jit / max(total, 1):.0f}%)")
print(f"in per-lane buffer loops: {100 * sum(by.values()) / max(jit, 1):.0f}% of the JIT samples")
for k, v in by.most_common(12):
    print(f"  {100 * v / max(jit, 1):5.1f}%  {k}")
PY
