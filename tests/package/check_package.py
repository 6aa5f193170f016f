#!/usr/bin/python3
"""The installed package and the Debian package, from a finished build folder.

  install          `cmake --install` into a temporary prefix: the expected files, the installed
                   command's --version and --data-dir, a shipped config validated there
  outside_project  a project of its own, outside the tree, built against that prefix with
                   find_package(vehicles): a program linking vehicles::vehicles, and a plug-in
                   made by vehicles_add_plugin that defines the entry point and no framework code
  deb              `cpack -G DEB`: the package's fields and files, and the command of its
                   extracted tree (--version, --data-dir, validate)

Each check works in a temporary folder of its own and leaves the build folder as it was (apart
from the install_manifest.txt that `cmake --install` writes there).
"""
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile


def run(args, timeout=600, **kw):
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout, **kw)


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def expect(condition, message):
    if not condition:
        fail(message)


def ran(args, what, **kw):
    """Runs args, which must succeed; returns its standard output."""
    r = run(args, **kw)
    expect(r.returncode == 0, "%s: exit %d\n%s\n%s" % (what, r.returncode, r.stdout, r.stderr))
    return r.stdout


def install(opts, prefix):
    ran([opts.cmake, "--install", opts.build, "--prefix", prefix], "cmake --install")


def one(pattern, what):
    found = sorted(glob.glob(pattern, recursive=True))
    expect(len(found) == 1, "%s: expected one file %s, found %s" % (what, pattern, found))
    return found[0]


def check_command(opts, root, where):
    """The command of an installed tree ROOT (a prefix, or an extracted package's usr/): its
    version, its data folder (ROOT/share/vehicles) and a shipped config validated there."""
    vehicles = os.path.join(root, "bin", "vehicles")
    version = ran([vehicles, "--version"], where + ": vehicles --version")
    expect(version == "vehicles %s\n" % opts.version,
           "%s: vehicles --version printed %r, expected 'vehicles %s'" % (where, version,
                                                                        opts.version))
    data = ran([vehicles, "--data-dir"], where + ": vehicles --data-dir").strip()
    expected = os.path.realpath(os.path.join(root, "share", "vehicles"))
    expect(data == expected,
           "%s: vehicles --data-dir printed %r, expected %r" % (where, data, expected))
    # Files that name others by relative paths (a vehicle its robot model, an experiment its
    # scenario, every config the schema): they hold together in the installed tree.
    configs = os.path.join(data, "configs")
    for args in ([os.path.join(configs, "vehicles", "fear_avoid.json"), "--robot",
                  os.path.join(configs, "robots", "epuck.json")],
                 [os.path.join(configs, "mobbing", "experiment.json")]):
        out = ran([vehicles, "validate"] + args, where + ": vehicles validate " + args[0],
                  cwd=root)
        expect(": ok (" in out, "%s: validate %s: %s" % (where, args[0], out))
    schema = json.load(open(os.path.join(data, "schema", "vehicles.schema.json")))
    expect("$schema" in schema, where + ": the installed schema is not a JSON Schema")
    print("%s: vehicles --version: %s; --data-dir: %s; validate: ok" % (where, version.strip(),
                                                                      data))
    return vehicles


def check_python(opts, root, where):
    """The Python package of an installed tree ROOT, when the build made it (python/ in the
    build folder): lib/python3/dist-packages/vehicles/, importable by Debian's python3 and
    validating a shipped config of ROOT/share/vehicles."""
    if not os.path.isdir(os.path.join(opts.build, "python", "vehicles")):
        print("%s: no Python module in this build (VEHICLES_BUILD_PYTHON is off)" % where)
        return
    package = os.path.join(root, "lib", "python3", "dist-packages")
    expect(os.path.isfile(os.path.join(package, "vehicles", "__init__.py")),
           "%s: not installed: lib/python3/dist-packages/vehicles/__init__.py" % where)
    one(os.path.join(package, "vehicles", "_vehicles*.so"), where + ": the extension")
    config = os.path.join(root, "share", "vehicles", "configs", "mobbing", "world.json")
    out = ran(["/usr/bin/python3", "-c", "import sys, vehicles; print(vehicles.__version__); "
               "print(vehicles.__file__); print(vehicles.validate(sys.argv[1])); "
               "print(vehicles.data_dir())", config],
              where + ": python3 -c 'import vehicles'", env=dict(os.environ, PYTHONPATH=package))
    version, path, validated, data = out.splitlines()
    expect(os.path.realpath(data) == os.path.realpath(os.path.join(root, "share", "vehicles")),
           "%s: vehicles.data_dir() is %s" % (where, data))
    expect(version == opts.version, "%s: vehicles.__version__ is %r" % (where, version))
    expect(os.path.realpath(path).startswith(os.path.realpath(package)),
           "%s: python3 imported vehicles from %s" % (where, path))
    expect(validated.startswith(config + ": ok (scenario"),
           "%s: vehicles.validate: %r" % (where, validated))
    print("%s: the Python package imports and validates (%s)" % (where, validated))


def check_install(opts):
    with tempfile.TemporaryDirectory(prefix="vehicles-install-") as prefix:
        install(opts, prefix)
        for path in ["bin/vehicles", "include/vehicles/plugin.h", "include/vehicles/version.h",
                     "include/vehicles/builtins.h", "include/vehicles/testing.h",
                     "share/vehicles/configs/robots/epuck.json",
                     "share/vehicles/schema/vehicles.schema.json",
                     "share/vehicles/examples/02_custom_behavior.cpp"]:
            expect(os.path.isfile(os.path.join(prefix, path)), "not installed: " + path)
        # The libraries and the CMake package in one library folder (lib, or Debian's
        # lib/<triplet> when the prefix is /usr), as vehiclesTargets.cmake expects.
        core = one(os.path.join(prefix, "lib*", "**", "libvehicles_core.a"), "install")
        libdir = os.path.dirname(core)
        for module in ("behaviors", "arbiters", "builtins", "sim", "experiment", "viewer"):
            expect(os.path.isfile(os.path.join(libdir, "libvehicles_%s.a" % module)),
                   "not installed beside libvehicles_core.a: libvehicles_%s.a" % module)
        for name in ("vehiclesConfig.cmake", "vehiclesConfigVersion.cmake",
                     "vehiclesTargets.cmake", "vehiclesPlugin.cmake"):
            expect(os.path.isfile(os.path.join(libdir, "cmake", "vehicles", name)),
                   "not installed: %s/cmake/vehicles/%s" % (os.path.relpath(libdir, prefix),
                                                            name))
        top = sorted(os.listdir(prefix))
        expect(set(top) <= {"bin", "include", "lib", "lib64", "share"},
               "installed outside bin, include, lib and share: %s" % top)
        files = [os.path.join(d, f) for d, _, fs in os.walk(prefix) for f in fs]
        size = sum(os.path.getsize(f) for f in files)
        print("installed %d files, %.1f MB, libraries in %s" % (len(files), size / 1e6,
                                                               os.path.relpath(libdir, prefix)))
        vehicles = check_command(opts, prefix, "installed")
        check_python(opts, prefix, "installed")
        # Through a symbolic link (as in a folder on PATH), the data are still the prefix's.
        with tempfile.TemporaryDirectory(prefix="vehicles-link-") as elsewhere:
            link = os.path.join(elsewhere, "vehicles")
            os.symlink(vehicles, link)
            data = ran([link, "--data-dir"], "vehicles --data-dir through a link").strip()
            expect(data == os.path.realpath(os.path.join(prefix, "share", "vehicles")),
                   "vehicles --data-dir through a link printed %r" % data)
    # The command in its build folder, which has no share/vehicles beside it: the source tree.
    data = ran([opts.vehicles, "--data-dir"],
               "the build folder's vehicles --data-dir").strip()
    expect(data == os.path.realpath(opts.source),
           "the build folder's vehicles --data-dir printed %r, not the source tree" % data)


OUTSIDE_CMAKE = """cmake_minimum_required(VERSION 3.25)
project(outside LANGUAGES CXX)
find_package(vehicles %s REQUIRED)
add_executable(count_types count_types.cpp)
target_link_libraries(count_types PRIVATE vehicles::vehicles)
vehicles_add_plugin(empty_plugin empty_plugin.cpp)
"""

COUNT_TYPES = """// The built-in behaviours and arbiters, counted through the installed libraries.
#include <cstdio>

#include "vehicles/builtins.h"

int main() {
  std::printf("%zu\\n", vehicles::builtinRegistry().types().size());
  return 0;
}
"""

EMPTY_PLUGIN = """// A plug-in that registers nothing, built against the installed headers only.
#include <vehicles/core/registry.h>
#include <vehicles/experiment/metric.h>
#include <vehicles/plugin.h>

namespace {
void registerNothing(vehicles::PluginHost&) {}
}  // namespace

VEHICLES_PLUGIN("empty", "0.0.1", registerNothing)
"""


def defined_dynamic_symbols(library):
    out = ran(["nm", "-D", "--defined-only", library], "nm -D " + library)
    return {line.split()[-1] for line in out.splitlines() if line.strip()}


def check_outside_project(opts):
    with tempfile.TemporaryDirectory(prefix="vehicles-outside-") as d:
        prefix = os.path.join(d, "prefix")
        source = os.path.join(d, "source")
        build = os.path.join(d, "build")
        install(opts, prefix)
        os.makedirs(source)
        for name, text in [("CMakeLists.txt", OUTSIDE_CMAKE % opts.version),
                           ("count_types.cpp", COUNT_TYPES), ("empty_plugin.cpp", EMPTY_PLUGIN)]:
            with open(os.path.join(source, name), "w") as f:
                f.write(text)
        ran([opts.cmake, "-S", source, "-B", build, "-G", opts.generator,
             "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_CXX_COMPILER=" + opts.cxx,
             "-DCMAKE_PREFIX_PATH=" + prefix], "configuring the outside project")
        with open(os.path.join(build, "CMakeCache.txt")) as f:
            found = re.search(r"^vehicles_DIR:PATH=(.*)$", f.read(), flags=re.M)
        expect(found and found.group(1).startswith(prefix),
               "find_package(vehicles) found %s, not the prefix" % (found and found.group(1)))
        ran([opts.cmake, "--build", build, "-j", "2"], "building the outside project")

        count = ran([os.path.join(build, "count_types")], "count_types").strip()
        listed = json.loads(ran([os.path.join(prefix, "bin", "vehicles"), "list", "--json"],
                                "vehicles list --json"))
        nodes = [t for t in listed if t["kind"] in ("behavior", "arbiter")]
        expect(count == str(len(nodes)),
               "count_types (vehicles::vehicles) printed %r; vehicles list has %d behaviours "
               "and arbiters" % (count, len(nodes)))
        print("outside program (vehicles::vehicles): %s built-in behaviours and arbiters" % count)

        plugin = os.path.join(build, "libempty_plugin.so")
        expect(os.path.isfile(plugin), "vehicles_add_plugin made no libempty_plugin.so: %s" %
               sorted(os.listdir(build)))
        symbols = defined_dynamic_symbols(plugin)
        expect("vehicles_plugin_info" in symbols,
               "libempty_plugin.so does not export vehicles_plugin_info")
        expect("vehicles_symbol_table_marker" not in symbols,
               "libempty_plugin.so defines vehicles_symbol_table_marker: it holds a copy of the "
               "framework's libraries")
        needed = ran(["readelf", "-d", plugin], "readelf -d")
        expect("libvehicles" not in needed, "the plug-in needs a framework library: " + needed)
        print("outside plug-in (vehicles_add_plugin): libempty_plugin.so exports "
              "vehicles_plugin_info, defines no vehicles_symbol_table_marker")


def package_names(depends):
    """The package names of a Depends field: "a (>= 1), b" -> ["a", "b"]."""
    return sorted(item.split("(")[0].strip() for item in depends.split(",") if item.strip())


def check_deb(opts):
    with tempfile.TemporaryDirectory(prefix="vehicles-deb-") as d:
        out = ran([opts.cpack, "-G", "DEB", "-B", d], "cpack -G DEB", cwd=opts.build)
        deb = one(os.path.join(d, "*.deb"), "cpack -G DEB (%s)" % out)
        fields = {}
        for name in ("Package", "Version", "Architecture", "Maintainer", "Depends",
                     "Recommends"):
            fields[name] = ran(["dpkg-deb", "-f", deb, name], "dpkg-deb -f " + name).strip()
        expect(fields["Package"] == "vehicles", "Package: %r" % fields["Package"])
        expect(fields["Version"] == opts.version, "Version: %r" % fields["Version"])
        for depends in ("libc6", "libstdc++6", "libfmt9"):
            expect(depends in fields["Depends"], "Depends lacks %s: %r" % (depends,
                                                                         fields["Depends"]))
        for recommends in ("libeigen3-dev", "nlohmann-json3-dev", "libfmt-dev", "libboost-dev"):
            expect(recommends in fields["Recommends"],
                   "Recommends lacks %s: %r" % (recommends, fields["Recommends"]))

        listing = ran(["dpkg-deb", "-c", deb], "dpkg-deb -c")
        paths = [line.split()[5] for line in listing.splitlines() if line.strip()]
        outside = [p for p in paths if not (p.startswith("./usr/") or p == "./")]
        expect(not outside, "files outside /usr: %s" % outside[:5])
        for path in ["./usr/bin/vehicles", "./usr/include/vehicles/plugin.h",
                     "./usr/include/vehicles/version.h",
                     "./usr/share/vehicles/configs/robots/epuck.json",
                     "./usr/share/vehicles/schema/vehicles.schema.json"]:
            expect(path in paths, "dpkg-deb -c lists no %s" % path)
        for name in ("vehiclesConfig.cmake", "vehiclesTargets.cmake", "vehiclesPlugin.cmake"):
            expect([p for p in paths if re.match(r"\./usr/lib/(.*/)?cmake/vehicles/%s$" % name, p)],
                   "dpkg-deb -c lists no usr/lib/.../cmake/vehicles/" + name)
        expect([p for p in paths if re.match(r"\./usr/lib/(.*/)?libvehicles_core\.a$", p)],
               "dpkg-deb -c lists no usr/lib/.../libvehicles_core.a")
        files = [p for p in paths if not p.endswith("/")]
        print("%s: %.1f MB, %d files; Depends: %s; Recommends: %s" % (
            os.path.basename(deb), os.path.getsize(deb) / 1e6, len(files), fields["Depends"],
            fields["Recommends"]))

        tree = os.path.join(d, "extracted")
        ran(["dpkg-deb", "-x", deb, tree], "dpkg-deb -x")
        check_command(opts, os.path.join(tree, "usr"), "extracted .deb")
        check_python(opts, os.path.join(tree, "usr"), "extracted .deb")

        # Depends is written out in CMakeLists.txt; where dpkg-dev is installed, it must name
        # the packages dpkg-shlibdeps finds for the command (their versions may differ).
        if shutil.which("dpkg-shlibdeps"):
            work = os.path.join(d, "shlibdeps")
            os.makedirs(os.path.join(work, "debian"))
            open(os.path.join(work, "debian", "control"), "w").close()
            found = ran(["dpkg-shlibdeps", "-O", os.path.join(tree, "usr", "bin", "vehicles")],
                        "dpkg-shlibdeps", cwd=work)
            shlibs = package_names(found.split("=", 1)[1])
            expect(package_names(fields["Depends"]) == shlibs,
                   "Depends (%s) names other packages than dpkg-shlibdeps (%s): update "
                   "CPACK_DEBIAN_PACKAGE_DEPENDS" % (fields["Depends"], found.strip()))
            print("Depends names what dpkg-shlibdeps finds: %s" % ", ".join(shlibs))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", required=True, help="the build folder")
    parser.add_argument("--source", required=True, help="the source folder it was built from")
    parser.add_argument("--vehicles", required=True, help="the build folder's vehicles command")
    parser.add_argument("--cmake", required=True)
    parser.add_argument("--cpack", required=True)
    parser.add_argument("--cxx", required=True, help="the build's C++ compiler")
    parser.add_argument("--generator", required=True, help="the build's CMake generator")
    parser.add_argument("--version", required=True, help="the project's version")
    parser.add_argument("check", choices=["install", "outside_project", "deb"])
    opts = parser.parse_args()
    opts.build = os.path.realpath(opts.build)
    {"install": check_install, "outside_project": check_outside_project,
     "deb": check_deb}[opts.check](opts)


if __name__ == "__main__":
    main()
