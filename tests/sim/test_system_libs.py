"""Missing system libraries are reported with the package that provides them."""

import pytest

from sim import system_libs
from sim.system_libs import MissingSystemLibrary, SystemLibrary


def test_installed_libraries_load():
    assert system_libs.is_loadable(system_libs.LIBUSB)
    assert system_libs.is_loadable(system_libs.EGL)


def test_a_missing_library_names_its_package_and_the_command():
    absent = SystemLibrary("libleaftwin-absent.so.7", "leaftwin-absent-pkg", "a test")
    with pytest.raises(MissingSystemLibrary) as info:
        system_libs.require(absent)
    assert "leaftwin-absent-pkg" in str(info.value)
    assert "apt-get install -y leaftwin-absent-pkg" in str(info.value)


def test_no_gl_backend_names_egl_and_mesa(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.setattr(system_libs, "is_loadable", lambda library: False)
    with pytest.raises(MissingSystemLibrary, match="libegl1 and libgl1-mesa-dri"):
        system_libs.choose_gl_backend()


def test_backend_falls_back_to_osmesa(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.setattr(system_libs, "is_loadable", lambda lib: lib is system_libs.OSMESA)
    assert system_libs.choose_gl_backend() == "osmesa"


def test_open3d_load_error_is_explained():
    error = OSError("libusb-1.0.so.0: cannot open shared object file: No such file or directory")
    assert "libusb-1.0-0" in system_libs.explain_load_error(error)
    assert system_libs.explain_load_error(OSError("something else")) is None
