"""Import Open3D lazily, providing ``libusb-1.0.so.0`` from the ``libusb-package`` wheel.

Open3D's wheel links libusb, which a minimal machine lacks; loading the copy shipped on
PyPI with RTLD_GLOBAL before the import satisfies the dynamic linker.
"""

from __future__ import annotations

import ctypes
import functools


@functools.cache
def open3d():
    try:
        import open3d as o3d  # noqa: F401
    except ImportError as exc:
        if "libusb" not in str(exc):
            raise
        import libusb_package

        ctypes.CDLL(str(libusb_package.get_library_path()), mode=ctypes.RTLD_GLOBAL)
        import open3d as o3d
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    return o3d
