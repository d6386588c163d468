"""Run an SSP (dist/SfjrmClosedLoop.ssp) with libcosim's SSP loader (libcosimpy
CosimExecution.from_ssp_file), in a child process like libcosim_run.py, since libcosim ends its host
process on some failed loads:

    python libcosim_ssp_run.py CONFIG.json OUT.npy

CONFIG: {"ssp", "steps", "step_ns" (optional: without it the step is the SSD's own, from its
DefaultExperiment's com.opensimulationplatform FixedStepAlgorithm annotation)}.
OUT: a structured array, one row per communication point k = 0..steps, with the columns "step",
"time_ns", "time" and every plant and controller output, read with libcosim_run.save_outputs (libcosimc
directly: libcosimpy's reader drops step 0). The report (slave names, variables, final time) goes to
stdout as one JSON line starting with "RESULT ".
"""

import json
import sys

from libcosim_run import CONTROLLER_OUTPUTS, PLANT_OUTPUTS, fail, last_error, save_outputs, variables


def main(config_path, out_path):
    from libcosimpy._internal import libcosimc
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    config = json.loads(open(config_path).read())
    log_output_level(CosimLogLevel.WARNING)
    try:
        execution = CosimExecution.from_ssp_file(config["ssp"], config.get("step_ns"))
    except AssertionError:  # libcosimpy asserts on a NULL execution
        fail(f"cosim_ssp_execution_create failed for {config['ssp']}: {last_error()}")
    index = {name: execution.slave_index_from_instance_name(name) for name in ("plant", "controller")}
    if None in index.values():
        fail(f"components not found: {index}", slaves=[s.name.decode() for s in execution.slave_infos()])
    found = {name: variables(execution, i) for name, i in index.items()}

    count = int(config["steps"]) + 1
    observer = CosimObserver.create_time_series(count)
    if not execution.add_observer(observer):
        fail(f"add_observer failed: {last_error()}")
    observed = [("plant", n) for n in PLANT_OUTPUTS] + [("controller", n) for n in CONTROLLER_OUTPUTS]
    for slave, name in observed:
        if not observer.start_time_series(index[slave], found[slave][name][0], CosimVariableType.REAL):
            fail(f"start_time_series {slave}.{name} failed: {last_error()}")

    if not execution.step(int(config["steps"])):
        fail(f"execution.step failed: {last_error()}", current_time=execution.status().current_time)

    save_outputs(libcosimc(), observer, [(index[slave], found[slave][name][0], name) for slave, name in observed],
                 count, out_path)
    print("RESULT " + json.dumps({"ok": True, "slaves": index, "variables": found,
                                  "final_time_ns": int(execution.status().current_time)}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
