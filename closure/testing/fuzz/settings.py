"""A campaign's settings (campaign.json, its id) and its plan of shards.

Settings are n, seed, families, methods and shard_size; family f's share of the n cases is cut
into shards ``{"family", "seed", "shard", "start", "count"}`` of ``shard_size`` consecutive
indices (`plan`, in canonical order), each named by its key ``family/seed/shard`` (`shard_key`).
"""

from __future__ import annotations

import hashlib
import json
import os

from closure.testing import harness as H
from closure.testing.fuzz.files import PARAMS
from closure.testing.generators import FAMILIES

#: about a minute on the 2-core reference machine across all families and methods
DEFAULT_N = 900
FORMAT, LEGACY = "closure-campaign/2", "closure-campaign/1"
SETTINGS = ("n", "seed", "families", "methods", "shard_size")
#: campaign.json is a few hundred bytes
MAX_PARAMS_BYTES = 1 << 16
#: a plan is held in memory: at most this many shards
MAX_SHARDS = 1_000_000
#: a shard's arrays are allocated whole (about 450 bytes a case per method): at most this many cases
MAX_SHARD_SIZE = 100_000
#: cases in a campaign (about 3 CPU-years at 100 cases per second)
MAX_N = 10 ** 10


def plan(n, seed, families, shard_size):
    """Shard specs (dicts) of a campaign, in their canonical order."""
    per = [n // len(families) + (1 if i < n % len(families) else 0) for i in range(len(families))]
    specs = []
    for fam, count in zip(families, per):
        for s in range(0, count, shard_size):
            specs.append({"family": fam, "seed": seed, "shard": s // shard_size, "start": s,
                          "count": min(shard_size, count - s)})
    return specs


def shard_key(spec):
    return f"{spec['family']}/{spec['seed']}/{spec['shard']}"


def campaign_id(settings):
    """16 hex digits: the hash of a campaign's settings (n, seed, families, methods, shard_size)."""
    canon = json.dumps({k: settings[k] for k in SETTINGS}, sort_keys=True)
    return hashlib.sha256(canon.encode()).hexdigest()[:16]


def new_params(n, seed, families, methods, shard_size):
    s = {"n": n, "seed": seed, "families": list(families), "methods": list(methods), "shard_size": shard_size}
    return {"format": FORMAT, "id": campaign_id(s), **s}


def is_int(x, lo=None):
    return isinstance(x, int) and not isinstance(x, bool) and (lo is None or x >= lo)


def check_settings(s, where, error=None):
    """FileError (or `error`, an exception class) unless `s` holds valid settings (also bounds the
    plan's size)."""
    from closure.testing.case import FileError

    def bad(msg):
        raise (error or FileError)(f"{where}: {msg}")

    if not is_int(s.get("n"), 1) or s["n"] > MAX_N:
        bad(f"n is {s.get('n')!r:.40}: a positive integer, at most {MAX_N:.0e}")
    if not is_int(s.get("seed")) or abs(s["seed"]) > 2 ** 63:
        bad(f"seed is {s.get('seed')!r:.40}: an integer")
    if not is_int(s.get("shard_size"), 1) or s["shard_size"] > MAX_SHARD_SIZE:
        # a shard is computed in memory at once: 10^9 cases would allocate tens of GiB
        bad(f"shard_size is {s.get('shard_size')!r:.40}: a positive integer, at most {MAX_SHARD_SIZE}")
    fams = s.get("families")
    if not (isinstance(fams, list) and fams and all(isinstance(f, str) and f in FAMILIES for f in fams)
            and len(set(fams)) == len(fams)):
        bad(f"families is {fams!r:.80}: distinct names among {', '.join(FAMILIES)}")
    ms = s.get("methods")
    if not (isinstance(ms, list) and ms and len(set(map(str, ms))) == len(ms)
            and all(isinstance(m, str) and H.is_method_name(m) for m in ms)):
        bad(f"methods is {ms!r:.80}: distinct names among {', '.join(H.METHODS)} or module:function")
    if s["n"] // s["shard_size"] + len(fams) > MAX_SHARDS:
        bad(f"n={s['n']} in shards of {s['shard_size']} is more than {MAX_SHARDS} shards: use a larger shard_size")


def read_params(out):
    """The checked settings of the campaign in folder `out` (with its id; a campaign.json of
    format closure-campaign/1, written before ids, gets the id of its settings)."""
    from closure.testing.case import FileError, parse_json, read_bytes

    path = os.path.join(out, PARAMS)
    data = parse_json(read_bytes(path, what="campaign settings", max_bytes=MAX_PARAMS_BYTES),
                      what="campaign settings", name=path)
    if not isinstance(data, dict) or data.get("format") not in (FORMAT, LEGACY):
        raise FileError(f"{path} is not the settings of a closure campaign (format {FORMAT!r})")
    check_settings(data, path)
    cid = campaign_id(data)
    if data["format"] == FORMAT and data.get("id") != cid:
        raise FileError(f"{path}: id is {data.get('id')!r:.40} but the settings hash to {cid}: an edited file")
    return {**{k: data[k] for k in SETTINGS}, "format": data["format"], "id": cid}
