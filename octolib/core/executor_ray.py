"""The Ray executor: one Ray task per chunk, on a local Ray (loopback only) or a cluster."""

from __future__ import annotations

import os

from octolib.core.executor import Executor, _call, _cores

# Ray's switch for multi-machine clusters (on by default on Linux). Off, Ray takes 127.0.0.1
# as this node's address (ray._private.services.get_node_ip_address), and the GCS, raylet,
# object manager, agents and workers of a local Ray listen there and nowhere else. Ray 2.60
# has no bind option: ``ray.init(_node_ip_address="127.0.0.1")`` is turned back into the
# host's address (services.resolve_ip_for_localhost) while the switch is on.
RAY_CLUSTER_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"


def _ray_cluster_switch(ray_constants, enabled: bool | None) -> None:
    """Set Ray's cluster switch in the environment (read by the processes Ray starts) and in
    the imported ``ray_constants`` (read once, when ray was first imported); ``None``
    removes it, back to Ray's default."""
    if enabled is None:
        os.environ.pop(RAY_CLUSTER_ENV, None)
    else:
        os.environ[RAY_CLUSTER_ENV] = "1" if enabled else "0"
    ray_constants.ENABLE_RAY_CLUSTER = ray_constants.env_bool(
        RAY_CLUSTER_ENV, not ray_constants.IS_WINDOWS_OR_OSX
    )


def _on_loopback(address: str) -> bool:
    """Whether a Ray address (``host:port``, ``[::1]:port``, ``ray://host:port``) names
    this machine's loopback."""
    import ipaddress

    host = address.split("://", 1)[-1].rsplit(":", 1)[0].strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class RayExecutor(Executor):
    """Ray tasks, one per chunk (``num_cpus=1`` each). ``address`` (or ``RAY_ADDRESS``) joins
    a running cluster; otherwise a local Ray with ``workers`` CPUs (0: all cores) is started,
    with its dashboard off and every process listening on 127.0.0.1 only (set
    ``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=1`` to have it listen on all interfaces, as Ray does
    by default on Linux).
    Ray retries a task whose worker died once; an exception raised by the chunk is not
    retried. Workers must be able to import ``octolib`` (same environment on every node)."""

    name = "ray"

    def __init__(
        self, workers: int = 0, address: str | None = None, runtime_env: dict | None = None
    ):
        if workers < 0:
            raise ValueError(f"workers={workers}: use 0 for all CPUs or a positive count")
        self.address = address or os.environ.get("RAY_ADDRESS") or None
        self._want = workers
        self.runtime_env = runtime_env
        self._inflight = 0
        self._remote = None
        self._loopback_set = False  # this executor set Ray's cluster switch off

    def _ray(self):
        if self.address:
            # Ray >= 2.59 starts clusters with token auth on, but a client joining by address
            # sends no token unless told to (read when ray is imported); token mode works
            # with clusters that have auth off too
            os.environ.setdefault("RAY_AUTH_MODE", "token")
        try:
            import ray
        except ImportError as err:
            raise ImportError(
                "executor 'ray' needs Ray: pip install -r environment-ray.txt "
                "(README: 'Running profile paper on a Ray cluster')"
            ) from err
        if not ray.is_initialized():
            os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
            kw: dict = {
                "include_dashboard": False,
                "log_to_driver": False,
                "ignore_reinit_error": True,
            }
            if self.runtime_env:
                kw["runtime_env"] = self.runtime_env
            # a Ray on this machine only: started here, or joined on a loopback address (a
            # driver with the switch on hung joining a loopback-only Ray, in the test)
            local = not self.address or _on_loopback(self.address)
            if local and RAY_CLUSTER_ENV not in os.environ:  # else the user's choice stands
                from ray._private import ray_constants

                _ray_cluster_switch(ray_constants, False)
                self._loopback_set = True
            try:
                if self.address:
                    ray.init(address=self.address, **kw)
                else:
                    ray.init(num_cpus=self._want or _cores(), **kw)
            except BaseException:
                self._restore_cluster_switch()
                raise
        if self._remote is None:
            self._remote = ray.remote(num_cpus=1, max_retries=1)(_call)
        return ray

    def start_local(self) -> str:
        """Start (or join) Ray in this process; the address other processes can join."""
        ray = self._ray()
        return ray.get_runtime_context().gcs_address

    @property
    def workers(self) -> int:
        ray = self._ray()
        cpus = int(ray.cluster_resources().get("CPU", 1))
        return min(self._want, cpus) if self._want else cpus

    def running(self) -> int:
        return self._inflight

    def describe(self) -> dict:
        return {"executor": self.name, "workers": self.workers, "address": self.address or "local"}

    def map(self, fn, chunks, shared):
        ray = self._ray()
        limit = self.workers  # chunks in flight: exactly the workers asked for
        shared_ref = ray.put(shared)
        queue = list(chunks)
        running: dict = {}
        try:
            while queue or running:
                while queue and len(running) < limit:
                    c = queue.pop(0)
                    running[self._remote.remote(fn, c, shared_ref, 1)] = c
                self._inflight = min(len(running), self.workers)
                ready, _ = ray.wait(list(running), num_returns=1)
                for ref in ready:
                    c = running.pop(ref)
                    try:
                        yield c, ray.get(ref), None
                    except Exception as err:
                        yield c, None, str(err)
        except BaseException:
            for ref in running:
                ray.cancel(ref, force=True)
            raise
        finally:
            self._inflight = 0

    def close(self) -> None:
        import ray

        if ray.is_initialized():
            ray.shutdown()
        self._remote = None
        self._restore_cluster_switch()

    def _restore_cluster_switch(self) -> None:
        """Undo the loopback switch once this executor's local Ray is gone, so a later join
        of a remote cluster from this process resolves this node's address as Ray would."""
        if self._loopback_set:
            from ray._private import ray_constants

            _ray_cluster_switch(ray_constants, None)
            self._loopback_set = False
