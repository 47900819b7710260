"""Build of wip_pin's optional compiled evaluator, ``wip_pin._reduced_kkt`` (everything else is in pyproject.toml).

The extension is compiled against the headers and libraries of the pin wheel
in the build environment (``site-packages/cmeel.prefix``) and the Eigen 3.4
headers of ``cmeel-eigen``; it uses Pinocchio's Model and Data by layout, so
at run time ``wip_pin.compiled`` loads it only for the same pin version, and
falls back to the Python evaluator otherwise. ``optional=True``: without a
compiler, or when the build fails, wip_pin installs without it.
"""

import importlib.util
import pathlib
import sys

from setuptools import Extension, setup


def cmeel_prefixes() -> list[pathlib.Path]:
    """Every ``site-packages/cmeel.prefix`` this (possibly isolated) build can see, pinocchio's first."""
    found: list[pathlib.Path] = []
    spec = importlib.util.find_spec("pinocchio")
    if spec is not None and spec.origin:
        for parent in pathlib.Path(spec.origin).resolve().parents:
            if parent.name == "cmeel.prefix":
                found.append(parent)
                break
    for entry in sys.path:
        prefix = pathlib.Path(entry) / "cmeel.prefix"
        if prefix.is_dir() and prefix.resolve() not in found:
            found.append(prefix.resolve())
    return found


def extensions() -> list[Extension]:
    """The extension, or none when pinocchio's or Eigen's headers or numpy are missing."""
    try:
        import numpy
    except ImportError:
        print("wip_pin: numpy not found, building without the compiled evaluator", file=sys.stderr)
        return []
    prefixes = cmeel_prefixes()
    pinocchio = next((p for p in prefixes if (p / "include/pinocchio/config.hpp").is_file()), None)
    eigen = next((p / "include/eigen3" for p in prefixes if (p / "include/eigen3/Eigen/Core").is_file()), None)
    if pinocchio is None or eigen is None:
        print("wip_pin: pinocchio or Eigen headers not found, building without the compiled evaluator", file=sys.stderr)
        return []
    return [
        Extension(
            "wip_pin._reduced_kkt",
            ["wip_pin/_reduced_kkt.cpp"],
            include_dirs=[str(pinocchio / "include"), str(eigen), numpy.get_include()],
            library_dirs=[str(pinocchio / "lib")],
            libraries=["pinocchio_default", "boost_python311"],
            # pinocchio's INTERFACE_COMPILE_DEFINITIONS (lib/cmake/pinocchio/pinocchioTargets.cmake)
            define_macros=[
                ("PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", None),
                ("BOOST_MPL_LIMIT_LIST_SIZE", "30"),
                ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
                ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
                ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"),
                ("NDEBUG", None),
            ],
            extra_compile_args=["-std=c++17", "-O2", "-g0", "-fvisibility=hidden", "-Wno-deprecated-declarations"],
            # at run time the libraries are those the import of pinocchio already loaded (same
            # soname); failing that, the environment's site-packages/cmeel.prefix/lib
            runtime_library_dirs=["$ORIGIN/../cmeel.prefix/lib"],
            language="c++",
            optional=True,
        )
    ]


setup(ext_modules=extensions())
