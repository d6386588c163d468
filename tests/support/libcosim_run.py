"""Run FlexibleJointPlant and SmcHgoController in libcosim (libcosimpy, FMI Library importer).

Meant to run in a child process, since libcosim ends its host process on some failed loads:

    python libcosim_run.py CONFIG.json OUT.npy

CONFIG: {"plant_fmu", "controller_fmu", "step_ns", "steps", "output_feedback",
         "plant": {name: value}, "controller": {name: value}}
OUT: a structured array, one row per communication point k = 0..steps (the observer's samples),
with the columns "step", "time_ns", "time" and every plant and controller output. The run's own
report (variables libcosim found, errors) goes to stdout as one JSON line starting with "RESULT ";
libcosim's log (level warning: the FMUs' warnings and errors) goes to stdout too.

Connections by value reference, as the interface spec says: plant theta1 -> controller y,
controller u -> plant tau, and in state feedback plant xi1..xi4 -> controller xi1..xi4. The value
references are the ones libcosim itself read from each modelDescription.xml.
"""

import ctypes
import json
import sys
from ctypes import c_double, c_int, c_int64, c_size_t, c_uint32, c_void_p

import numpy as np

PLANT_OUTPUTS = ["theta1", "omega1", "theta2", "omega2", "xi1", "xi2", "xi3", "xi4", "d"]
CONTROLLER_OUTPUTS = ["u", "u_smc", "s", "xi_hat1", "xi_hat2", "xi_hat3", "xi_hat4"]
XI = ["xi1", "xi2", "xi3", "xi4"]


def fail(message, **extra):
    print("RESULT " + json.dumps({"ok": False, "error": message, **extra}), flush=True)
    sys.exit(2)


def variables(execution, index):
    """name -> (value reference, type, causality, variability) as libcosim sees them."""
    out = {}
    for v in execution.slave_variables(index):
        out[v.name.decode()] = (int(v.reference), int(v.type), int(v.causality), int(v.variability))
    return out


def samples(lib, observer, index, vr, count):
    """All samples of one Real variable from a time-series observer, with step numbers and times (ns).

    Calls libcosimc directly: libcosimpy's wrapper drops the samples whose step number is 0.
    """
    get = lib.cosim_observer_slave_get_real_samples
    get.restype = c_int64
    get.argtypes = [c_void_p, c_int, c_uint32, c_int64, c_size_t,
                    c_double * count, c_int64 * count, c_int64 * count]
    values, steps, times = (c_double * count)(), (c_int64 * count)(), (c_int64 * count)()
    n = get(ctypes.cast(observer.ptr(), c_void_p), index, vr, 0, count, values, steps, times)
    if n < 0:
        fail(f"cosim_observer_slave_get_real_samples failed for vr {vr}: {last_error()}")
    return np.array(steps[:n]), np.array(times[:n]), np.array(values[:n])


def save_outputs(lib, observer, observed, count, out_path):
    """Saves the samples of every observed (slave index, value reference, output name) to out_path: a
    structured array with the columns step, time_ns, time and the outputs, on the grid they share."""
    columns, step_numbers, times_ns = {}, None, None
    for index, vr, name in observed:
        steps, times, values = samples(lib, observer, index, vr, count)
        if step_numbers is None:
            step_numbers, times_ns = steps, times
        elif not (np.array_equal(steps, step_numbers) and np.array_equal(times, times_ns)):
            fail(f"{name}: samples not on the common grid")
        columns[name] = values
    names = ["step", "time_ns", "time"] + PLANT_OUTPUTS + CONTROLLER_OUTPUTS
    arrays = [step_numbers.astype(float), times_ns.astype(float), times_ns / 1e9] + [columns[n] for n in names[3:]]
    np.save(out_path, np.rec.fromarrays(arrays, names=names))


def last_error():
    from libcosimpy._internal import get_last_error_message
    return get_last_error_message()


def main(config_path, out_path):
    from libcosimpy._internal import libcosimc
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    config = json.loads(open(config_path).read())
    log_output_level(CosimLogLevel.WARNING)  # FMU warnings and errors are printed (to stdout), nothing else
    execution = CosimExecution.from_step_size(int(config["step_ns"]))
    slaves = [CosimLocalSlave(config["plant_fmu"], "plant"), CosimLocalSlave(config["controller_fmu"], "controller")]
    for slave, path in zip(slaves, (config["plant_fmu"], config["controller_fmu"])):
        if not slave.ptr():  # passing the NULL on to cosim_execution_add_slave would segfault
            fail(f"cosim_local_slave_create failed for {path}: {last_error()}")
    plant, ctrl = (execution.add_local_slave(s) for s in slaves)
    if plant < 0 or ctrl < 0:
        fail(f"add_local_slave failed: {last_error()}")
    pv, cv = variables(execution, plant), variables(execution, ctrl)

    def connect(src, src_vars, name_out, dst, dst_vars, name_in):
        rc = execution.connect_real_variables(src, src_vars[name_out][0], dst, dst_vars[name_in][0])
        if rc != 0:
            fail(f"connect {name_out} -> {name_in} failed: {last_error()}")

    connect(plant, pv, "theta1", ctrl, cv, "y")
    connect(ctrl, cv, "u", plant, pv, "tau")
    if not config["output_feedback"]:
        for name in XI:
            connect(plant, pv, name, ctrl, cv, name)

    setters = {0: execution.real_initial_value, 1: execution.integer_initial_value, 3: execution.boolean_initial_value}
    start = [(plant, pv, config.get("plant", {})),
             (ctrl, cv, {"output_feedback": bool(config["output_feedback"]), **config.get("controller", {})})]
    for index, found, values in start:
        for name, value in values.items():
            vr, kind, _, _ = found[name]
            if not setters[kind](index, vr, value):
                fail(f"initial value {name} = {value} refused: {last_error()}")

    count = int(config["steps"]) + 1
    observer = CosimObserver.create_time_series(count)
    if not execution.add_observer(observer):
        fail(f"add_observer failed: {last_error()}")
    observed = [(plant, pv, n) for n in PLANT_OUTPUTS] + [(ctrl, cv, n) for n in CONTROLLER_OUTPUTS]
    for index, found, name in observed:
        if not observer.start_time_series(index, found[name][0], CosimVariableType.REAL):
            fail(f"start_time_series {name} failed: {last_error()}")

    if not execution.step(int(config["steps"])):
        fail(f"execution.step failed: {last_error()}", current_time=execution.status().current_time)

    save_outputs(libcosimc(), observer, [(index, found[name][0], name) for index, found, name in observed],
                 count, out_path)
    print("RESULT " + json.dumps({"ok": True, "plant_variables": pv, "controller_variables": cv,
                                  "final_time_ns": int(execution.status().current_time)}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
