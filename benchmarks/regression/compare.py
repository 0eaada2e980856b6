"""Compare two snapshot folders of benchmarks/regression/snapshot.py: same status, signals bitwise, events.

usage: python benchmarks/regression/compare.py BEFORE AFTER
"""
import sys, json
from pathlib import Path
import numpy as np, pandas as pd
A, B = Path(sys.argv[1]), Path(sys.argv[2])
n = bad = 0; maxdiff = 0.0
for fa in sorted(A.rglob("*.json")):
    fb = B / fa.relative_to(A); n += 1
    if not fb.exists(): print("missing", fb); bad += 1; continue
    ja, jb = json.loads(fa.read_text()), json.loads(fb.read_text())
    if ja["status"] != jb["status"]: print("status", fa, ja, jb); bad += 1; continue
    sa, sb = fa.with_suffix(".parquet"), fb.with_suffix(".parquet")
    if sa.exists() != sb.exists(): print("signals presence differs", fa); bad += 1; continue
    if sa.exists():
        a, b = pd.read_parquet(sa), pd.read_parquet(sb)
        common = [c for c in a.columns if c in b.columns]
        if set(a.columns) != set(b.columns) or len(a) != len(b): print("shape", fa, set(a.columns) ^ set(b.columns), len(a), len(b)); bad += 1; continue
        va, vb = a[common].to_numpy(float), b[common].to_numpy(float)
        if not np.array_equal(va, vb, equal_nan=True):
            dd = float(np.nanmax(np.abs(va - vb))); maxdiff = max(maxdiff, dd); bad += 1; print("signals differ", fa, dd)
    ea, eb = fa.with_name(fa.stem + ".events.parquet"), fb.with_name(fb.stem + ".events.parquet")
    if ea.exists() or eb.exists():
        if not (ea.exists() and eb.exists()): print("events presence", fa); bad += 1; continue
        x, y = pd.read_parquet(ea), pd.read_parquet(eb)
        if not x.equals(y): print("events differ", fa); bad += 1
print(f"compared {n} runs, {bad} differ, max abs signal difference {maxdiff}")
