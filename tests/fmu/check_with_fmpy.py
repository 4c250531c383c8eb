#!/usr/bin/env python3
"""Checks the FMUs that build.py made against FMPy, an importer that is not ours:
each good FMU validates and simulates; the counter's FMU state round-trips
(get, set, serialize, deserialize) and it warns, discards and fails at the
steps asked; plain_gain refuses to save its state; the guid check, the
missing doStep and the logging rules behave as tests/fmu/README.md says.

    .venv/bin/python tests/fmu/check_with_fmpy.py DIR     (DIR as given to build.py --out)

If DIR also holds pythonfmu_gain.fmu (pythonfmu build -f tests/fmu/pythonfmu_gain.py -d DIR),
that one is validated and simulated too.

Prints one line per check and "N passed, N failed"; exits 1 if any failed.
"""

import os
import shutil
import sys
import tempfile
from ctypes import byref

from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2LastSuccessfulTime, fmi2Terminated
from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64
from fmpy.validation import validate_fmu

RESULTS = []


def check(name, condition, detail=""):
    RESULTS.append(bool(condition))
    print(("ok    " if condition else "FAIL  ") + name + ("" if condition else "  " + detail))


def raises(function, status=None):
    """The status of the FMICallException that function() raises, or None."""
    try:
        function()
    except FMICallException as e:
        return e.status if status is None or e.status == status else ("other", e.status)
    return None


class Log:
    """Collects (status, category, message) of an FMU's log calls."""

    def __init__(self):
        self.messages = []

    def fmi2(self):
        def log(env, instance_name, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(log)
        self._keep = callbacks.logger
        return callbacks

    def fmi3(self):
        def log(env, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        return log


def open_slave(path, unzipdir, log, logging_on=True):
    md = read_model_description(path)
    cls = FMU2Slave if md.fmiVersion == "2.0" else FMU3Slave
    slave = cls(
        guid=md.guid if md.fmiVersion == "2.0" else md.instantiationToken,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="instance1",
    )
    if md.fmiVersion == "2.0":
        slave.instantiate(callbacks=log.fmi2(), loggingOn=logging_on)
    else:
        slave.instantiate(loggingOn=logging_on, logMessage=log.fmi3())
    return md, slave


def vrs(md):
    return {v.name: v.valueReference for v in md.modelVariables}


def initialize(slave, md):
    if md.fmiVersion == "2.0":
        slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()


def do_step(slave, t, h):
    """The status of one doStep (0 OK, 1 warning, 2 discard, 3 error), through the
    raw function: FMPy's doStep does not return a warning."""
    try:
        if isinstance(slave, FMU2Slave):
            return slave.fmi2DoStep(slave.component, t, h, 1)
        flags = [fmi3Boolean() for _ in range(3)]
        last = fmi3Float64()
        status = slave.fmi3DoStep(slave.component, t, h, fmi3Boolean(True), *(byref(f) for f in flags), byref(last))
        if any(f.value for f in flags) or last.value != t + h:
            return ("unexpected doStep outputs", [f.value for f in flags], last.value)
        return status
    except FMICallException as e:
        return e.status


def counter_outputs(slave, md):
    r = vrs(md)
    if md.fmiVersion == "2.0":
        real = slave.getReal([r["sum"], r["v[1]"], r["v[2]"], r["v[3]"]])
        ints = slave.getInteger([r["steps"], r["flag_count"], r["n_total"]])
    else:
        real = slave.getFloat64([r["sum"], r["v"]], nValues=4)
        ints = slave.getInt32([r["steps"], r["flag_count"], r["n_total"]])
    return list(real), list(ints)


def set_inputs(slave, md, x, n_in, flag):
    r = vrs(md)
    if md.fmiVersion == "2.0":
        slave.setReal([r["x"]], [x])
        slave.setInteger([r["n_in"]], [n_in])
        slave.setBoolean([r["flag"]], [flag])
    else:
        slave.setFloat64([r["x"]], [x])
        slave.setInt32([r["n_in"]], [n_in])
        slave.setBoolean([r["flag"]], [flag])


def set_int(slave, md, name, value):
    if md.fmiVersion == "2.0":
        slave.setInteger([vrs(md)[name]], [value])
    else:
        slave.setInt32([vrs(md)[name]], [value])


def check_counter(path, tmp):
    label = os.path.basename(path)
    unzipdir = extract(path, os.path.join(tmp, label))
    log = Log()
    md, slave = open_slave(path, unzipdir, log)
    check(label + ": logs 'counter instantiated' once", log.messages == [(0, log_category_ok(md), "counter instantiated")], str(log.messages))
    initialize(slave, md)
    h = 0.01
    t = 0.0
    for i in range(3):
        set_inputs(slave, md, 2.0, 5, i % 2 == 0)
        check(label + ": step %d OK" % (i + 1), do_step(slave, t, h) == 0)
        t += h
    real, ints = counter_outputs(slave, md)
    check(label + ": after 3 steps sum = 3*1*2*0.01 and v = [sum, 2sum, 3sum]",
          abs(real[0] - 0.06) < 1e-15 and real[1:] == [real[0], 2 * real[0], 3 * real[0]], str(real))
    check(label + ": steps, flag_count, n_total = 3, 2, 15", ints == [3, 2, 15], str(ints))

    state = slave.getFMUState()
    blob = slave.serializeFMUState(state)
    check(label + ": serialized state has a fixed size", len(blob) > 56, str(len(blob)))
    for _ in range(2):
        do_step(slave, t, h)
        t += h
    _, ints_later = counter_outputs(slave, md)
    slave.setFMUState(state)
    real_back, ints_back = counter_outputs(slave, md)
    check(label + ": setFMUState restores the outputs", (real_back, ints_back) == (real, ints) and ints_later[0] == 5)
    restored = slave.deserializeFMUState(blob)
    slave.setFMUState(restored)
    check(label + ": deserialized state restores the same", counter_outputs(slave, md) == (real, ints))
    check(label + ": serialize(deserialize(b)) == b", slave.serializeFMUState(restored) == blob)
    check(label + ": deserialize of a truncated state is refused", raises(lambda: slave.deserializeFMUState(blob[:-1])) == 3)
    bad = bytearray(blob)
    bad[0] ^= 0xFF
    check(label + ": deserialize of a state with a wrong magic is refused", raises(lambda: slave.deserializeFMUState(bytes(bad))) == 3)
    slave.freeFMUState(restored)
    slave.freeFMUState(state)
    t = 0.03

    # The step number n is steps + 1: steps is 3, so the next step is 4.
    log.messages.clear()
    set_int(slave, md, "warn_at_step", 4)
    check(label + ": step 4 warns", do_step(slave, t, h) == 1 and log.messages[-1][2] == "asked to warn at step 4", str(log.messages))
    t += h
    check(label + ": a warned step is taken", counter_outputs(slave, md)[1][0] == 4)

    state = slave.getFMUState()
    set_int(slave, md, "discard_at_step", 5)
    status = do_step(slave, t, h)
    check(label + ": step 5 is discarded", status == 2 and log.messages[-1] == (2, "logStatusDiscard", "asked to discard at step 5"), str((status, log.messages)))
    check(label + ": a discarded step changes nothing", counter_outputs(slave, md)[1][0] == 4)
    if md.fmiVersion == "2.0":
        check(label + ": after a discard, lastSuccessfulTime is the step's start", abs(slave.getRealStatus(fmi2LastSuccessfulTime) - t) < 1e-15)
        check(label + ": after a discard, terminated is false", slave.getBooleanStatus(fmi2Terminated) == 0)
        check(label + ": after a discard, doStep is refused until setFMUstate", do_step(slave, t, h) == 3)
        slave.setFMUState(state)
    set_int(slave, md, "discard_at_step", -1)
    check(label + ": the retried step is taken", do_step(slave, t, h) == 0 and counter_outputs(slave, md)[1][0] == 5)
    t += h

    state = slave.getFMUState()
    set_int(slave, md, "fail_at_step", 6)
    status = do_step(slave, t, h)
    check(label + ": step 6 fails with its message", status == 3 and log.messages[-1] == (3, "logStatusError", "asked to fail at step 6"), str((status, log.messages)))
    check(label + ": after an error, doStep is refused", do_step(slave, t, h) == 3)
    slave.setFMUState(state)
    set_int(slave, md, "fail_at_step", -1)
    check(label + ": after setFMUState the run goes on", do_step(slave, t, h) == 0 and counter_outputs(slave, md)[1][0] == 6)
    t += h
    check(label + ": a doStep at the wrong time is refused", do_step(slave, t + 0.5, h) == 3)

    slave.terminate()
    slave.freeInstance()

    # With loggingOn false: FMI 2.0 still reports errors, FMI 3.0 reports nothing.
    quiet = Log()
    md, slave = open_slave(path, extract(path, os.path.join(tmp, label + "-quiet")), quiet, logging_on=False)
    initialize(slave, md)
    set_int(slave, md, "fail_at_step", 1)
    do_step(slave, 0.0, h)
    expected = [(3, "logStatusError", "asked to fail at step 1")] if md.fmiVersion == "2.0" else []
    check(label + ": loggingOn false logs only errors (FMI 2.0) or nothing (FMI 3.0)", quiet.messages == expected, str(quiet.messages))
    slave.freeInstance()


def log_category_ok(md):
    return "logStatusOK" if md.fmiVersion == "2.0" else "logEvents"


def check_gain(path, tmp, can_save):
    label = os.path.basename(path)
    log = Log()
    md, slave = open_slave(path, extract(path, os.path.join(tmp, label)), log)
    r = vrs(md)
    get = slave.getReal if md.fmiVersion == "2.0" else slave.getFloat64
    put = slave.setReal if md.fmiVersion == "2.0" else slave.setFloat64
    if md.fmiVersion == "2.0":
        slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    put([r["u"]], [1.5])
    check(label + ": in Initialization Mode y follows u at once", get([r["y"]]) == [3.0])
    slave.exitInitializationMode()
    put([r["u"]], [4.0])
    check(label + ": in Step Mode y waits for doStep", get([r["y"]]) == [3.0])
    do_step(slave, 0.0, 0.01)
    check(label + ": after doStep y = k * u", get([r["y"]]) == [8.0])
    check(label + ": k is fixed after initialization", raises(lambda: put([r["k"]], [1.0])) == 3)
    check(label + ": y cannot be set", raises(lambda: put([r["y"]], [1.0])) == 3)
    status = raises(lambda: slave.getFMUState())
    if can_save:
        check(label + ": getFMUState works", status is None)
    else:
        check(label + ": getFMUState is refused", status == 3 and "canGetAndSetFMUstate is false".lower() in log.messages[-1][2].lower(), str(log.messages[-1:]))
    slave.terminate()
    slave.freeInstance()


def check_refused_instantiation(path, tmp, expected_text):
    label = os.path.basename(path)
    log = Log()
    try:
        open_slave(path, extract(path, os.path.join(tmp, label)), log)
        instantiated = True
    except Exception:
        instantiated = False
    check(label + ": instantiation fails with a logged reason",
          not instantiated and any(expected_text in m for _, _, m in log.messages), str(log.messages))


def check_missing_symbol(path, tmp):
    label = os.path.basename(path)
    try:
        open_slave(path, extract(path, os.path.join(tmp, label)), Log())
        message = ""
    except Exception as e:
        message = str(e)
    check(label + ": FMPy refuses to load it", "DoStep" in message, message)


def _constant_input(name, value):
    import numpy as np

    return np.array([(0.0, value), (1.0, value)], dtype=[("time", np.float64), (name, np.float64)])


def main():
    out = sys.argv[1]
    tmp = tempfile.mkdtemp(prefix="fmu-check-")
    try:
        for name in ("gain", "counter", "plain_gain"):
            for version in (2, 3):
                path = os.path.join(out, "%s_fmi%d.fmu" % (name, version))
                problems = validate_fmu(path)
                check(os.path.basename(path) + ": fmpy validate finds no problem", problems == [], str(problems))
                result = simulate_fmu(path, stop_time=0.1, output_interval=0.01)
                check(os.path.basename(path) + ": fmpy simulate runs to 0.1", abs(result["time"][-1] - 0.1) < 1e-12)
        for version in (2, 3):
            check_counter(os.path.join(out, "counter_fmi%d.fmu" % version), tmp)
            check_gain(os.path.join(out, "gain_fmi%d.fmu" % version), tmp, True)
            check_gain(os.path.join(out, "plain_gain_fmi%d.fmu" % version), tmp, False)
        check_refused_instantiation(os.path.join(out, "guid_mismatch.fmu"), tmp,
                                    'guid "{00000000-0000-4000-8000-000000000000}" does not match the binary\'s "{a6f9c1d2-5b3e-4c7a-9e21-0d4b8f3a6c02}"')
        check_refused_instantiation(os.path.join(out, "guid_mismatch_fmi3.fmu"), tmp,
                                    'instantiationToken "{00000000-0000-4000-8000-000000000000}" does not match the binary\'s "{a6f9c1d2-5b3e-4c7a-9e21-0d4b8f3a6c03}"')
        check_missing_symbol(os.path.join(out, "missing_symbol.fmu"), tmp)
        check_missing_symbol(os.path.join(out, "missing_symbol_fmi3.fmu"), tmp)
        python_gain = os.path.join(out, "pythonfmu_gain.fmu")  # if pythonfmu built it there
        if os.path.exists(python_gain):
            check("pythonfmu_gain.fmu: fmpy validate finds no problem", validate_fmu(python_gain) == [])
            result = simulate_fmu(python_gain, stop_time=0.05, output_interval=0.01, start_values={"k": 3.0},
                                  input=_constant_input("u", 1.5))
            check("pythonfmu_gain.fmu: y is 0, then k*u after each step", list(result["y"]) == [0.0] + [4.5] * 5, str(result["y"]))
    finally:
        shutil.rmtree(tmp)
    passed = sum(RESULTS)
    print("%d passed, %d failed" % (passed, len(RESULTS) - passed))
    return 0 if passed == len(RESULTS) else 1


if __name__ == "__main__":
    sys.exit(main())
