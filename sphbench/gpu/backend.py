"""Which CUDA is at hand, and how the shared CPU functions are called from a kernel.

numba-cuda is optional (``pip install -e ".[cuda]"``). ``NUMBA_ENABLE_CUDASIM=1`` runs the kernels on numba's
CUDA simulator instead, as the tests do where there is no GPU.

The kernels call the solver's own inlined numba functions (ghost emission, the gathered pair sums, the EOS):
on a GPU numba-cuda compiles them into the kernel. The simulator runs a kernel as Python with its arrays
wrapped in its own types, which a compiled CPU function cannot take, so there ``device_function`` hands the
wrapped arrays' buffers to the compiled function instead: the same code runs, on the same memory.
"""

from __future__ import annotations

import os

from sphbench.core.errors import require

DEVICES = ("cpu", "cuda")


class DeviceUnavailable(RuntimeError):
    """``--device cuda`` without a CUDA device (or without numba-cuda): the CLI exits with status 2."""


def simulated() -> bool:
    """Are kernels run on numba's CUDA simulator?"""
    return os.environ.get("NUMBA_ENABLE_CUDASIM", "0") == "1"


def cuda_module():
    """``numba.cuda``, once a device (or the simulator) is known to be there; else DeviceUnavailable."""
    try:
        from numba import cuda
    except ImportError as err:   # pragma: no cover - numba without its cuda package
        raise DeviceUnavailable(f"--device cuda: numba-cuda is not installed ({err})") from None
    try:
        available = cuda.is_available()
    except Exception:   # a broken driver install reads as no device
        available = False
    if not available:
        raise DeviceUnavailable("--device cuda: no CUDA device was found (install numba-cuda and a driver, "
                                "or set NUMBA_ENABLE_CUDASIM=1 for the simulator)")
    return cuda


def check_device(device: str) -> None:
    """One line naming the parameter and its allowed values, for a device that is not cpu or cuda."""
    require(device in DEVICES, f"device must be one of {', '.join(DEVICES)}, got {device!r}")


def device_name() -> str:
    """The card's name (or the simulator's), for benchmarks and result files."""
    cuda = cuda_module()
    if simulated():
        return "numba CUDA simulator"
    name = cuda.get_current_device().name
    return name.decode() if isinstance(name, bytes) else str(name)


def _buffers(value):
    """The simulator's wrapped arrays (also inside tuples and named tuples) as the numpy arrays they wrap."""
    if isinstance(value, tuple):
        items = [_buffers(v) for v in value]
        return type(value)(*items) if hasattr(value, "_fields") else tuple(items)
    inner = value.__dict__.get("_item", value) if hasattr(value, "__dict__") else value
    return getattr(inner, "_ary", inner)


def device_function(fn):
    """``fn`` (an inlined numba function) as a kernel calls it: itself on a GPU, which compiles it into the
    kernel; on the simulator a wrapper that passes it the wrapped arrays' buffers."""
    if not simulated():
        return fn

    def on_buffers(*args):
        return fn(*(_buffers(a) for a in args))

    on_buffers.__name__ = getattr(fn, "__name__", "device_function")
    return on_buffers
