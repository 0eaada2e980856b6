"""Run the first K runs of each variant of every shipped pipeline with a short stop; store signals
named by pipeline/variant/index (independent of run ids, which hash FMU builds).

usage: python benchmarks/regression/snapshot.py <tree> <out_dir> [K] [STOP]
"""
import io, sys, time, json
from pathlib import Path
tree, out = Path(sys.argv[1]), Path(sys.argv[2])
K = int(sys.argv[3]) if len(sys.argv) > 3 else 1
STOP = sys.argv[4] if len(sys.argv) > 4 else "1.0"
sys.path.insert(0, str(tree))
import pandas as pd
from cosim.pipeline import engine
from cosim.pipeline import execute as ex
for p in sorted((tree / "pipelines").glob("*.yaml")):
    spec, runs = engine.prepare(p, [f"experiment.stop={STOP}"])
    seen, chosen = {}, []
    for r in runs:
        if "~" in r.variant:
            continue
        i = seen.get(r.variant, 0)
        if i < K:
            seen[r.variant] = i + 1
            chosen.append((f"{r.variant}.{i}", r))
    t0 = time.time()
    d = out / spec.name
    d.mkdir(parents=True, exist_ok=True)
    for key, r in chosen:
        o = ex.execute_run(r, [], False)
        rec = o.record
        status = rec["status"] if isinstance(rec, dict) else rec.status
        err = rec.get("error", "") if isinstance(rec, dict) else rec.error
        (d / f"{key}.json").write_text(json.dumps({"status": status, "error": err}))
        sig = o.signals
        if sig is not None:
            if isinstance(sig, (bytes, bytearray)):
                sig = pd.read_parquet(io.BytesIO(sig))
            sig.drop(columns=["run_id"]).to_parquet(d / f"{key}.parquet")
            ev = o.events if hasattr(o, "events") else None
            if ev is None and hasattr(o, "run"):
                ev = pd.DataFrame(o.run.events or {})
            if isinstance(ev, dict):
                ev = pd.DataFrame(ev)
            if ev is not None and len(ev):
                ev.drop(columns=["run_id"]).reset_index(drop=True).to_parquet(d / f"{key}.events.parquet")
    print(f"{spec.name}: {len(chosen)} runs in {time.time()-t0:.1f}s", flush=True)
