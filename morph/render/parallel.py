"""Rendering on every core, or on a Dask cluster: chunks of frames, each worker its own plotter.

Software GL (Mesa's llvmpipe) renders one frame with a few threads and leaves most of a large
machine idle. Here the frames are cut into contiguous chunks of :data:`CHUNK`; worker processes,
each with its own offscreen :class:`~morph.render.plotter.Scene` built once, render them and send
back the images, which the calling process writes in order (so the encoder overlaps with the
rendering). Every worker renders with the same scene, camera and style, so the pictures are
bit-identical to rendering in one process. Mesa's thread count is set per worker
(``LP_NUM_THREADS`` = cores / workers) so that the workers do not oversubscribe the machine.

Local workers come from ``multiprocessing`` (forked on Linux: they start in milliseconds and do
not re-run the caller's script; elsewhere spawned, which needs the usual ``__main__`` guard); at
most two chunks per worker are in flight, so memory does
not grow with the number of frames. Workers ignore SIGINT (the terminal sends it to the whole
process group): the calling process stops them on any error, Ctrl-C or SIGTERM, and nothing is
left running. With a ``dask.distributed`` scheduler address the same chunks go to the cluster's
workers (start them with one thread each: ``dask worker ADDRESS --nthreads 1``).
"""

from __future__ import annotations

import asyncio
import multiprocessing
import os
import signal
import sys
import threading
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..machine import available_cores
from .framing import Camera
from .style import RenderStyle

__all__ = ["SceneSpec", "render_parallel", "render_chunk", "available_cores", "CHUNK",
           "connect_scheduler"]

#: Frames per task.
CHUNK = 8
#: Chunks in flight per worker.
IN_FLIGHT = 2
#: Seconds to wait for a Dask scheduler to accept the connection.
CONNECT_TIMEOUT = 10.0
#: Seconds for the whole handshake with a scheduler (connection and first answer).
HANDSHAKE_TIMEOUT = 15.0


@dataclass(frozen=True)
class SceneSpec:
    """Everything a worker needs to build the plotter: the same for every worker.

    Attributes
    ----------
    cells : ndarray, shape (M, 3) or (L, 2)
        Triangles, or links between landmarks.
    n_vertices, panels : int
    bounds : ndarray, shape (2, 3)
    camera : Camera
    style : RenderStyle
    mesa_threads : int
        llvmpipe threads per worker (``LP_NUM_THREADS``).
    """

    cells: np.ndarray
    n_vertices: int
    panels: int
    bounds: np.ndarray
    camera: Camera
    style: RenderStyle
    mesa_threads: int = 1


# One scene per worker process (and per spec: a Dask worker may serve several renders), built
# on first use; the lock keeps a multi-threaded worker from driving one plotter twice at once.
_SCENES: dict[int, object] = {}
_LOCK = threading.Lock()


def _scene(spec: SceneSpec):
    from .plotter import Scene

    key = id(spec)
    if key not in _SCENES:
        # Before the first GL context of this process: Mesa reads it then.
        os.environ["LP_NUM_THREADS"] = str(spec.mesa_threads)
        _SCENES.clear()  # a new render: the previous one's plotter is not needed any more
        _SCENES[key] = (spec, Scene(spec.cells, spec.n_vertices, spec.panels, spec.bounds,
                                    spec.camera, spec.style))
    return _SCENES[key][1]


def render_chunk(spec: SceneSpec, chunk: tuple) -> tuple[list[np.ndarray], list]:
    """Render a chunk of frames with this process's plotter for ``spec``: ``(points, values,
    views)``, shapes (F, panels, N, 3), (F, panels, N) or None, (F, 3, 3) or None; return the
    images and the panels' camera positions."""
    points, values, views = chunk
    with _LOCK:
        scene = _scene(spec)
        images = [scene.render(list(points[i]), None if values is None else list(values[i]),
                               None if views is None else views[i])
                  for i in range(len(points))]
        return images, scene.cameras()


def _init_worker(spec: SceneSpec) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when to stop
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    global _WORKER_SPEC
    _WORKER_SPEC = spec


_WORKER_SPEC: SceneSpec | None = None


def _render_in_worker(chunk: np.ndarray):
    return render_chunk(_WORKER_SPEC, chunk)


def _chunks(frames: Iterable[tuple]) -> Iterator[tuple]:
    """Frames ``(points, values, view)`` (one array per panel for the first two; values and
    view may be None) in chunks of :data:`CHUNK`, stacked (see :func:`render_chunk`)."""
    block = []
    for item in frames:
        block.append(item)
        if len(block) == CHUNK:
            yield _stacked(block)
            block = []
    if block:
        yield _stacked(block)


def _stacked(block: list) -> tuple:
    points = np.stack([np.stack([np.asarray(p, dtype=float) for p in pts])
                       for pts, _, _ in block])
    values = (None if block[0][1] is None
              else np.stack([np.stack([np.asarray(v, np.float32) for v in vals])
                             for _, vals, _ in block]))
    views = None if block[0][2] is None else np.array([view for _, _, view in block], float)
    return points, values, views


def _context():
    # fork: workers start in milliseconds with the libraries already imported, and the
    # caller's script is not re-run (spawn and forkserver re-import __main__). The parent has
    # no plotter of its own while the workers render.
    if sys.platform.startswith("linux"):
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")  # pragma: no cover - needs a __main__ guard


def render_parallel(frames: Iterable[tuple], spec: SceneSpec,
                    write: Callable[[np.ndarray], None], *, jobs: int = 2,
                    scheduler: str | None = None) -> tuple[int, list]:
    """Render ``frames`` with ``jobs`` worker processes, or on the
    Dask cluster at ``scheduler``, calling ``write`` on each image in order.

    Parameters
    ----------
    frames : iterable of (points, values, view)
        One (N, 3) array per panel; one (N,) array per panel or None; a camera position or
        None.
    spec : SceneSpec
    write : callable
        Called with each RGB image, in frame order.
    jobs : int, default: 2
        Local worker processes (ignored with ``scheduler``).
    scheduler : str, optional
        A ``dask.distributed`` scheduler address (``tcp://host:8786``).

    Returns
    -------
    n_frames : int
    cameras : list
        The panels' camera positions.
    """
    if scheduler is not None:
        return _render_on_dask(frames, spec, write, scheduler)
    if jobs < 1:
        raise InvalidInputError(f"`jobs` must be at least 1, got {jobs}")
    pool = _context().Pool(jobs, initializer=_init_worker, initargs=(spec,))
    try:
        count, cameras = _stream(frames, lambda c: pool.apply_async(_render_in_worker, (c,)),
                                 lambda r: r.get(), jobs, write)
        pool.close()
        pool.join()
        return count, cameras
    finally:
        # Any failure, Ctrl-C or SIGTERM: stop every worker now (terminate is a no-op after a
        # clean close and join).
        pool.terminate()
        pool.join()


def _stream(frames, submit, result, workers: int, write) -> tuple[int, list]:
    """Submit chunks with at most IN_FLIGHT per worker outstanding; write results in order."""
    pending: deque = deque()
    count, cameras = 0, []
    chunks = _chunks(frames)
    exhausted = False
    while True:
        while not exhausted and len(pending) < IN_FLIGHT * workers:
            chunk = next(chunks, None)
            if chunk is None:
                exhausted = True
            else:
                pending.append(submit(chunk))
        if not pending:
            return count, cameras
        images, cameras = result(pending.popleft())
        for img in images:
            write(img)
            count += 1


async def _probe_scheduler(scheduler: str, timeout: float) -> None:
    """Connect with Dask's own protocol, ask the peer who it is, and raise unless it is a
    scheduler; each step within ``timeout``."""
    from distributed.comm import connect

    connect_within = min(CONNECT_TIMEOUT, timeout)  # a refused port is retried until then
    comm = await asyncio.wait_for(connect(scheduler, timeout=connect_within), timeout)
    try:
        await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), timeout)
        reply = await asyncio.wait_for(comm.read(), timeout)
    finally:
        comm.abort()
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        raise ValueError(f"the peer says it is {reply!r:.60}")


def connect_scheduler(scheduler: str, *, timeout: float = HANDSHAKE_TIMEOUT):
    """A ``distributed.Client`` of the Dask scheduler at ``scheduler``, with its worker count.

    The whole handshake is bounded (``timeout`` seconds): the connection is made in a daemon
    thread, because a TCP service that accepts but never answers (an HTTP server, a silent
    listener) makes ``Client`` wait for ever despite its ``timeout``. Only ``tcp://``
    addresses (or ``host:port``) are taken: TLS needs security settings that morph does not
    pass, and other transports stall before failing.

    Parameters
    ----------
    scheduler : str
    timeout : float, default: HANDSHAKE_TIMEOUT

    Returns
    -------
    client : distributed.Client
    workers : int
    """
    try:
        from distributed import Client
    except ImportError:
        raise InvalidInputError(
            "`scheduler` needs dask.distributed: pip install 'morph-shapes[dask]'") from None
    from distributed.comm.addressing import parse_address, parse_host_port

    try:  # the address's form first: a Client made from a bad one hangs when collected
        scheme, location = parse_address(scheduler)
        parse_host_port(location)
    except (ValueError, TypeError) as exc:
        raise InvalidInputError(
            f"the Dask scheduler address {scheduler!r} is not of the form tcp://host:8786 "
            f"({exc})") from None
    if scheme != "tcp":
        raise InvalidInputError(f"the Dask scheduler address {scheduler!r}: only tcp:// "
                                f"addresses are supported, not {scheme}://")
    outcome: dict = {}

    def handshake() -> None:
        try:
            # The protocol first, with every step bounded: a Client half-made against a
            # service that is not Dask's blocks the process's exit for its own timeout.
            asyncio.run(_probe_scheduler(scheduler, timeout))
            client = Client(scheduler, timeout=min(CONNECT_TIMEOUT, timeout),
                            set_as_default=False)
            try:
                outcome["workers"] = len(client.scheduler_info().get("workers", {}))
            except BaseException:
                client.close()
                raise
            outcome["client"] = client
        except BaseException as exc:  # handed to the caller's thread
            outcome["error"] = exc

    thread = threading.Thread(target=handshake, name="morph-dask-connect", daemon=True)
    thread.start()
    thread.join(timeout)
    if thread.is_alive():
        raise InvalidInputError(f"the Dask scheduler at {scheduler} did not answer within "
                                f"{timeout:g} s; is a Dask scheduler listening there?")
    exc = outcome.get("error")
    if exc is not None:
        if not isinstance(exc, Exception):  # KeyboardInterrupt, Terminated
            raise exc
        if isinstance(exc, OSError | TimeoutError):
            raise InvalidInputError(f"cannot reach the Dask scheduler at {scheduler}: "
                                    f"{exc}") from None
        # Anything else is what a service that is not Dask's makes the protocol do (an HTTP
        # reply read as a frame length asks for exabytes).
        raise InvalidInputError(f"what answers at {scheduler} is not a Dask scheduler "
                                f"({type(exc).__name__})") from None
    return outcome["client"], max(1, outcome["workers"])


def _render_on_dask(frames, spec: SceneSpec, write, scheduler: str) -> tuple[int, list]:
    client, workers = connect_scheduler(scheduler)
    futures: list = []
    try:
        remote_spec = client.scatter(spec, broadcast=True, hash=False)

        def submit(chunk):
            fut = client.submit(render_chunk, remote_spec, chunk, pure=False)
            futures.append(fut)
            return fut

        return _stream(frames, submit, lambda f: f.result(), workers, write)
    finally:
        client.cancel(futures)
        client.close()
