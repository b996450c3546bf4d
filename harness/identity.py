"""A job's identity: the hash of its config that names its record folder (``<algorithm>__<env>__seed<N>__<hash>``).

Committed records are found again by this hash, so what goes into it changes only with the method: a time
estimate, the kernels that computed a result and the module a function lives in are kept out.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

#: Hyperparameters that choose how a result is computed, not what: kept out of the config hash (and recorded
#: beside it), so that a record is found again whichever kernels made it.
UNHASHED_HYPERPARAMS = ("implementation",)


#: Functions and classes that a config names (``module:object``) and that moved to another module since
#: records were made with them: the name now -> the name the records were made with. A module move is not
#: a change of method, so :func:`config_hash` hashes the old name and the moved experiments' records keep
#: their hashes (and folders). Add a line here when moving anything a config names; never remove one.
MOVED_NAMES: dict[str, str] = {
    "reproductions.ch6.task:run": "agents.ensembles.experiment:run",
    "reproductions.ch7.task:run": "agents.ensembles.lsb_experiment:run",
    "reproductions.ch4.task:noise_sweep": "envs.panda.check_scripted:noise_sweep",
    "reproductions.ch4.task:noise_dims_sweep": "envs.panda.check_scripted:noise_dims_sweep",
}
#: The keys of a job's config whose values name a ``module:object`` (``eval_hooks``: a list of them).
NAME_KEYS = ("entry", "env_entry_point", "eval_hooks")


def _as_recorded(name: Any) -> Any:
    return MOVED_NAMES.get(name, name) if isinstance(name, str) else name


def config_hash(config: dict[str, Any]) -> str:
    # A time estimate is not part of a job's identity: revising it must not orphan records.
    ident = {k: v for k, v in config.items() if k != "estimated_seconds"}
    for key in NAME_KEYS:
        if key in ident:
            value = ident[key]
            ident[key] = [_as_recorded(v) for v in value] if isinstance(value, list) else _as_recorded(value)
    hyperparams = ident.get("hyperparams")
    if isinstance(hyperparams, dict) and any(k in hyperparams for k in UNHASHED_HYPERPARAMS):
        ident["hyperparams"] = {k: v for k, v in hyperparams.items() if k not in UNHASHED_HYPERPARAMS}
    blob = json.dumps(ident, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:8]
