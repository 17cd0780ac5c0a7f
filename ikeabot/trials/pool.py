"""Running trials in parallel: local processes (concurrent.futures), or a Ray cluster through Ray's API.

Both call run.run_trial(config, seed) for seeds seed0 .. seed0 + n - 1 and
return the results in seed order, so a sweep gives the same file wherever it
ran. `ray_address` is "auto" (a running cluster found by Ray), "local" (start
one in this process) or an address such as "ray://host:10001".
"""
from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

from .run import TrialConfig, TrialResult, run_trial


def run_local(config: TrialConfig, seeds: list[int], workers: int = 2) -> list[TrialResult]:
    if workers <= 1 or len(seeds) <= 1:
        return [run_trial(config, s) for s in seeds]
    with ProcessPoolExecutor(max_workers=min(workers, len(seeds))) as pool:
        return list(pool.map(run_trial, [config] * len(seeds), seeds))


def run_ray(config: TrialConfig, seeds: list[int], address: str, num_cpus: int | None = None) -> list[TrialResult]:
    import ray

    started = False
    if not ray.is_initialized():
        kwargs = {"ignore_reinit_error": True, "log_to_driver": False, "include_dashboard": False}
        if address == "local":
            ray.init(num_cpus=num_cpus or 2, **kwargs)
        else:
            ray.init(address=address, **kwargs)
        started = True
    try:
        remote = ray.remote(num_cpus=1)(run_trial)
        refs = [remote.remote(config, s) for s in seeds]
        return list(ray.get(refs))
    finally:
        if started:
            ray.shutdown()
