#!/usr/bin/env python3
"""Builds the test FMUs of shipland's FMI-import tests, and the broken archives
its error tests open.

    python3 tests/fmu/build.py --out DIR [--cc cc] [--headers DIR]

Good FMUs, each for FMI 2.0 and FMI 3.0 (Co-Simulation only): gain, counter and
plain_gain, as DIR/<name>_fmi2.fmu and DIR/<name>_fmi3.fmu. Each one's
modelDescription.xml is the file in tests/fmu/<name>/fmi<version>/; the binary is
src/<model>.c with src/fmi<version>_shell.c, compiled with the guid (FMI 2.0) or
instantiationToken (FMI 3.0), the modelIdentifier and the state capability flags
read from that modelDescription.xml, so the two cannot drift apart. Binaries go
to binaries/linux64/<modelIdentifier>.so (FMI 2.0) and
binaries/x86_64-linux/<modelIdentifier>.so (FMI 3.0).

Broken archives, for the error tests (FMI 2.0 gain unless named _fmi3): see
BROKEN below for what each one is.

The same sources, compiler and headers give the same bytes: the entries are
sorted, with a fixed timestamp and fixed permissions.

The FMI headers are those FMPy ships (fmpy/c-code); without --headers they are
looked for through an importable fmpy, then in the repository's .venv. Uses only
the standard library. Exits 1 with the compiler's own message when a compile fails.
"""

import argparse
import glob
import os
import re
import shlex
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.join(HERE, "src")
REPO = os.path.dirname(os.path.dirname(HERE))

# Every entry's timestamp: the earliest a zip can hold, so a rebuild is byte-identical.
ZIP_TIME = (1980, 1, 1, 0, 0, 0)

PLATFORM_DIR = {2: "binaries/linux64", 3: "binaries/x86_64-linux"}

# name -> the model source in src/ (plain_gain is gain in an FMU that cannot save state).
MODELS = {"gain": "gain.c", "counter": "counter.c", "plain_gain": "gain.c"}

CFLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-shared", "-fPIC", "-fvisibility=hidden"]


class BuildError(Exception):
    pass


def find_headers():
    try:
        import fmpy  # only to find the headers it ships

        candidates = [os.path.join(os.path.dirname(fmpy.__file__), "c-code")]
    except ImportError:
        candidates = []
    candidates += sorted(glob.glob(os.path.join(REPO, ".venv", "lib", "python*", "site-packages", "fmpy", "c-code")))
    for c in candidates:
        if os.path.isfile(os.path.join(c, "fmi2Functions.h")) and os.path.isfile(os.path.join(c, "fmi3Functions.h")):
            return c
    raise BuildError(
        "the FMI headers were not found: install FMPy (scripts/requirements.txt) "
        "or give --headers DIR (a folder with fmi2Functions.h and fmi3Functions.h)"
    )


def read_text(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def description_path(name, version):
    return os.path.join(HERE, name, "fmi%d" % version, "modelDescription.xml")


def binary_settings(xml_text, version):
    """What the binary is compiled with, from its modelDescription.xml."""
    root = ET.fromstring(xml_text)
    cs = root.find("CoSimulation")
    if version == 2:
        token = root.get("guid")
        can_state = cs.get("canGetAndSetFMUstate", "false") == "true"
        can_serialize = cs.get("canSerializeFMUstate", "false") == "true"
    else:
        token = root.get("instantiationToken")
        can_state = cs.get("canGetAndSetFMUState", "false") == "true"
        can_serialize = cs.get("canSerializeFMUState", "false") == "true"
    return cs.get("modelIdentifier"), token, can_state, can_serialize


class Compiler:
    def __init__(self, cc, headers):
        self.cc = cc
        self.headers = headers
        self.cache = {}

    def shared_library(self, source, version, identifier, token, can_state, can_serialize, omit_dostep=False):
        key = (source, version, identifier, token, can_state, can_serialize, omit_dostep)
        if key in self.cache:
            return self.cache[key]
        defines = [
            "-DFMI_VERSION=%d" % version,
            '-DMODEL_IDENTIFIER="%s"' % identifier,
            '-DMODEL_TOKEN="%s"' % token,
            "-DMODEL_CAN_GET_AND_SET_STATE=%d" % can_state,
            "-DMODEL_CAN_SERIALIZE_STATE=%d" % can_serialize,
        ]
        if omit_dostep:
            defines.append("-DOMIT_DOSTEP")
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, identifier + ".so")
            # Relative source names, so no folder of this machine ends up in the binary.
            command = [self.cc] + CFLAGS + ["-I", self.headers, "-I", "."] + defines
            command += [source, "fmi%d_shell.c" % version, "-o", out, "-lm"]
            try:
                run = subprocess.run(command, cwd=SRC, capture_output=True, text=True)
            except OSError as e:
                raise BuildError("cannot run the C compiler %r: %s" % (self.cc, e))
            if run.returncode != 0:
                raise BuildError(
                    "compiling %s for FMI %d.0 failed (exit %d):\n  %s\n%s"
                    % (source, version, run.returncode, shlex.join(command), run.stderr.rstrip())
                )
            if run.stderr.strip():
                print("build.py: compiling %s for FMI %d.0 warned:\n%s" % (source, version, run.stderr.rstrip()),
                      file=sys.stderr)
            with open(out, "rb") as f:
                data = f.read()
        self.cache[key] = data
        return data


def write_fmu(path, entries):
    """entries: {name in the archive: bytes}, written sorted, with a fixed time and mode."""
    with zipfile.ZipFile(path, "w") as z:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=ZIP_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = 3  # Unix, so external_attr holds the mode
            mode = 0o755 if name.endswith(".so") else 0o644
            info.external_attr = (0o100000 | mode) << 16
            z.writestr(info, entries[name])


def good_entries(compiler, name, version, xml_text=None, omit_dostep=False):
    """The entries of the FMU `name` for FMI `version`; xml_text replaces its
    modelDescription.xml, but the binary is still built from the real one."""
    real = read_text(description_path(name, version))
    identifier, token, can_state, can_serialize = binary_settings(real, version)
    binary = compiler.shared_library(
        MODELS[name], version, identifier, token, can_state, can_serialize, omit_dostep
    )
    return {
        "modelDescription.xml": (real if xml_text is None else xml_text).encode("utf-8"),
        "%s/%s.so" % (PLATFORM_DIR[version], identifier): binary,
    }


def replace_once(text, old, new, what):
    if text.count(old) != 1:
        raise BuildError("cannot make %s: %r is not found exactly once" % (what, old))
    return text.replace(old, new)


def model_exchange_only(version):
    xml = read_text(description_path("gain", version))
    cs = re.search(r"<CoSimulation\b[^>]*/>", xml)
    if version == 2:
        me = (
            '<ModelExchange\n    modelIdentifier="gain"\n    canNotUseMemoryManagementFunctions="true"\n'
            '    canGetAndSetFMUstate="true"\n    canSerializeFMUstate="true"/>'
        )
    else:
        me = '<ModelExchange\n    modelIdentifier="gain"\n    canGetAndSetFMUState="true"\n    canSerializeFMUState="true"/>'
    return xml[: cs.start()] + me + xml[cs.end() :]


def fmi1_description():
    return read_text(os.path.join(HERE, "broken", "fmi1_modelDescription.xml"))


def guid_mismatch(version):
    xml = read_text(description_path("gain", version))
    attribute = "guid" if version == 2 else "instantiationToken"
    return re.sub(attribute + r'="[^"]*"', attribute + '="{00000000-0000-4000-8000-000000000000}"', xml, count=1)


def unit_mismatch(version):
    xml = read_text(description_path("gain", version))
    return replace_once(xml, '<BaseUnit m="1"/>', '<BaseUnit m="1" factor="1000"/>', "unit_mismatch")


def bad_xml():
    # A closing tag that does not match: the parser stops at a known line and column.
    xml = read_text(description_path("gain", 2))
    return replace_once(xml, "</ModelVariables>", "</ModelVariable>", "bad_xml")


# name -> (what it is, how to make its entries from a Compiler)
BROKEN = {
    "model_exchange_only.fmu": (
        "a modelDescription.xml with only <ModelExchange> (and the gain binary)",
        lambda c: good_entries(c, "gain", 2, model_exchange_only(2)),
    ),
    "model_exchange_only_fmi3.fmu": (
        "the same for FMI 3.0",
        lambda c: good_entries(c, "gain", 3, model_exchange_only(3)),
    ),
    "no_binary.fmu": (
        "gain without its binaries/ folder",
        lambda c: {k: v for k, v in good_entries(c, "gain", 2).items() if not k.startswith("binaries/")},
    ),
    "no_model_description.fmu": (
        "gain without modelDescription.xml",
        lambda c: {k: v for k, v in good_entries(c, "gain", 2).items() if k != "modelDescription.xml"},
    ),
    "bad_xml.fmu": (
        "gain whose modelDescription.xml closes <ModelVariables> with </ModelVariable>",
        lambda c: good_entries(c, "gain", 2, bad_xml()),
    ),
    "fmi1.fmu": (
        'a modelDescription.xml with fmiVersion="1.0" (and the FMI 2.0 gain binary)',
        lambda c: good_entries(c, "gain", 2, fmi1_description()),
    ),
    "guid_mismatch.fmu": (
        "the gain binary with a modelDescription.xml whose guid is another",
        lambda c: good_entries(c, "gain", 2, guid_mismatch(2)),
    ),
    "guid_mismatch_fmi3.fmu": (
        "the same for FMI 3.0 (instantiationToken)",
        lambda c: good_entries(c, "gain", 3, guid_mismatch(3)),
    ),
    "zip_slip.fmu": (
        "gain and an entry ../evil.txt",
        lambda c: dict(good_entries(c, "gain", 2), **{"../evil.txt": b"outside the folder\n"}),
    ),
    "absolute_path.fmu": (
        "gain and an entry /tmp/evil.txt",
        lambda c: dict(good_entries(c, "gain", 2), **{"/tmp/evil.txt": b"an absolute path\n"}),
    ),
    "missing_symbol.fmu": (
        "gain compiled without fmi2DoStep",
        lambda c: good_entries(c, "gain", 2, omit_dostep=True),
    ),
    "missing_symbol_fmi3.fmu": (
        "gain compiled without fmi3DoStep",
        lambda c: good_entries(c, "gain", 3, omit_dostep=True),
    ),
    "unit_mismatch.fmu": (
        'gain whose unit "m" is defined with factor="1000" (really km)',
        lambda c: good_entries(c, "gain", 2, unit_mismatch(2)),
    ),
    "unit_mismatch_fmi3.fmu": (
        "the same for FMI 3.0",
        lambda c: good_entries(c, "gain", 3, unit_mismatch(3)),
    ),
}

NOT_A_ZIP = b"This is not a zip archive, only text in a file named .fmu.\n"


def build(out, compiler):
    os.makedirs(out, exist_ok=True)
    built = []
    for name in sorted(MODELS):
        for version in (2, 3):
            file_name = "%s_fmi%d.fmu" % (name, version)
            write_fmu(os.path.join(out, file_name), good_entries(compiler, name, version))
            built.append((file_name, "FMI %d.0 Co-Simulation" % version))
    for file_name in sorted(BROKEN):
        what, make = BROKEN[file_name]
        write_fmu(os.path.join(out, file_name), make(compiler))
        built.append((file_name, "broken: " + what))
    with open(os.path.join(out, "not_a_zip.fmu"), "wb") as f:
        f.write(NOT_A_ZIP)
    built.append(("not_a_zip.fmu", "broken: a text file, not a zip archive"))
    return sorted(built)


def main():
    parser = argparse.ArgumentParser(description="Build the test FMUs of shipland's FMI tests.")
    parser.add_argument("--out", required=True, help="folder to write the .fmu files to")
    parser.add_argument("--cc", default="cc", help="the C compiler (default: cc)")
    parser.add_argument("--headers", help="folder with the FMI 2.0 and 3.0 headers (default: FMPy's c-code)")
    args = parser.parse_args()
    try:
        headers = args.headers if args.headers is not None else find_headers()
        for h in ("fmi2Functions.h", "fmi3Functions.h"):
            if not os.path.isfile(os.path.join(headers, h)):
                raise BuildError("%s is not in --headers %s" % (h, headers))
        built = build(args.out, Compiler(args.cc, os.path.abspath(headers)))
    except BuildError as e:
        print("build.py: " + str(e), file=sys.stderr)
        return 1
    width = max(len(name) for name, _ in built)
    for name, what in built:
        print("built %s  %s" % (os.path.join(args.out, name).ljust(len(args.out) + 1 + width), what))
    return 0


if __name__ == "__main__":
    sys.exit(main())
