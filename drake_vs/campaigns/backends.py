"""Where a campaign's chunks run: in this process (``serial``), in a pool of
spawned processes (``process``: each worker builds its own diagrams, as Drake's
Python systems cannot be shared across threads, and spawn rather than fork gives
each a fresh Drake), or on a dask.distributed cluster (``dask``). Each yields a
chunk's rows as it finishes; a chunk's rows do not depend on where it ran."""

import concurrent.futures
import multiprocessing
from concurrent.futures.process import BrokenProcessPool

from drake_vs.campaigns.engines import crashed_chunk, run_chunk

__all__ = ["BACKENDS", "WorkerLost", "run_chunks"]

BACKENDS = ("serial", "process", "dask")
DISTRIBUTED_HINT = "pip install drake_vs[distributed]"


class WorkerLost(RuntimeError):
    """A worker process died (killed, out of memory): the chunks that finished
    are kept, the others are to be resumed."""


def _serial(campaign, chunks):
    for chunk in chunks:
        yield run_chunk(campaign, chunk)


def _process(campaign, chunks, workers):
    context = multiprocessing.get_context("spawn")
    pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=context)
    try:
        futures = {pool.submit(run_chunk, campaign, chunk): chunk for chunk in chunks}
        yielded = set()
        for future in concurrent.futures.as_completed(futures):
            try:
                rows = future.result()
            except BrokenProcessPool:
                # Chunks that finished before the pool broke still count.
                for other in futures:
                    if other not in yielded and other.done() and not other.cancelled() \
                            and other.exception() is None:
                        yielded.add(other)
                        yield other.result()
                raise WorkerLost("a worker process died (killed or out of memory)") \
                    from None
            except Exception as e:  # noqa: BLE001 — e.g. a chunk that did not pickle.
                rows = crashed_chunk(campaign, futures[future], e)
            yielded.add(future)
            yield rows
    finally:
        pool.shutdown(wait=False, cancel_futures=True)


def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise ValueError(f"--backend dask needs dask.distributed: "
                         f"{DISTRIBUTED_HINT}") from None
    return distributed


def _dask(campaign, chunks, workers, scheduler):
    distributed = _import_distributed()
    cluster = None
    if scheduler:
        client = distributed.Client(scheduler)
    else:
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                           processes=True, dashboard_address=None)
        client = distributed.Client(cluster)
    try:
        futures = {client.submit(run_chunk, campaign, chunk, pure=False): chunk
                   for chunk in chunks}
        for future in distributed.as_completed(list(futures)):
            try:
                rows = future.result()
            except Exception as e:  # noqa: BLE001 — a lost worker's chunk is a row each.
                rows = crashed_chunk(campaign, futures[future], e)
            yield rows
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_chunks(campaign, chunks, *, backend="process", workers=1, scheduler=None):
    """Yields the rows of each chunk of ``chunks`` (lists of RunSpecs) as it
    finishes, in any order. Raises WorkerLost if a process worker dies (after
    yielding the chunks that finished)."""
    if backend == "serial":
        return _serial(campaign, chunks)
    if backend == "process":
        return _process(campaign, chunks, workers)
    if backend == "dask":
        _import_distributed()
        return _dask(campaign, chunks, workers, scheduler)
    raise ValueError(f"--backend: unknown {backend!r}; expected one of {BACKENDS}")
