#!/usr/bin/env python3
"""Compare two trees of outputs: every CSV field and JSON number must be the same double; text
other than numbers must be equal. Used to show that the shortest number format loses nothing."""
import csv, json, math, os, sys

def same_num(a, b):
    try:
        x, y = float(a), float(b)
    except ValueError:
        return a == b
    if math.isnan(x) and math.isnan(y):
        return True
    return x == y

def cmp_csv(p, q):
    ra = list(csv.reader(open(p))); rb = list(csv.reader(open(q)))
    if len(ra) != len(rb): return f"{len(ra)} vs {len(rb)} rows"
    for i, (x, y) in enumerate(zip(ra, rb)):
        if len(x) != len(y): return f"row {i}: {len(x)} vs {len(y)} fields"
        for a, b in zip(x, y):
            if not same_num(a, b): return f"row {i}: {a!r} vs {b!r}"
    return None

def cmp_json(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys(): return f"{path}: keys {sorted(set(a) ^ set(b))}"
        for k in a:
            r = cmp_json(a[k], b[k], path + "/" + k)
            if r: return r
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b): return f"{path}: {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            r = cmp_json(x, y, f"{path}[{i}]")
            if r: return r
        return None
    if isinstance(a, str) and isinstance(b, str):
        # strings holding numbers or controller specs (torque:0.10000000000000001 vs torque:0.1)
        if a == b: return None
        ta, tb = a.replace(':', ',').split(','), b.replace(':', ',').split(',')
        if len(ta) == len(tb) and all(same_num(x, y) for x, y in zip(ta, tb)): return None
        return f"{path}: {a!r} vs {b!r}"
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return None if same_num(str(a), str(b)) else f"{path}: {a} vs {b}"
    return None if a == b else f"{path}: {a!r} vs {b!r}"

def main(old, new):
    bad = 0; n = 0
    for root, _, files in os.walk(old):
        for f in files:
            p = os.path.join(root, f); q = os.path.join(new, os.path.relpath(p, old))
            if not os.path.exists(q): print("missing", q); bad += 1; continue
            n += 1
            if f.endswith('.csv'): r = cmp_csv(p, q)
            elif f.endswith('.json'):
                try: r = cmp_json(json.load(open(p)), json.load(open(q)))
                except json.JSONDecodeError: r = None if open(p).read() == open(q).read() else "differs"
            else:
                r = None if open(p, 'rb').read() == open(q, 'rb').read() else "bytes differ"
            if r: print(p, r); bad += 1
    print(f"{n} files compared, {bad} differ beyond number spelling")
    return 1 if bad else 0

sys.exit(main(sys.argv[1], sys.argv[2]))
