"""Builds skyrelay._core with CMake for `pip install --no-build-isolation .` (pyproject.toml).

The extension is the CMake target skyrelay_python of the normal build, configured for the
interpreter running pip. The build folder is build/pip (SKYRELAY_BUILD_DIR to change it);
CMAKE_BUILD_PARALLEL_LEVEL limits the compile jobs (default: every core).
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name: str) -> None:
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext: Extension) -> None:
        build_dir = Path(os.environ.get("SKYRELAY_BUILD_DIR", ROOT / "build" / "pip")).resolve()
        generator = ["-G", "Ninja"] if shutil.which("ninja") else []
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build_dir), *generator,
                        "-DCMAKE_BUILD_TYPE=Release", f"-DPython3_EXECUTABLE={sys.executable}",
                        "-DSKYRELAY_BUILD_TESTS=OFF", "-DSKYRELAY_BUILD_BENCH=OFF"], check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "skyrelay_python",
                        "-j", jobs], check=True)
        built = sorted((build_dir / "python" / "skyrelay").glob("_core*.so"))
        if not built:
            raise RuntimeError(f"CMake built no skyrelay/_core*.so in {build_dir}")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[-1], target)


setup(ext_modules=[CMakeExtension("skyrelay._core")], cmdclass={"build_ext": CMakeBuild})
