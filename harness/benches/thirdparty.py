"""Times third-party masters on an SSP package that `harness export-ssp` wrote, for `harness bench`.

    python thirdparty.py libcosim|fmpy SYSTEM.ssp STEP STOP comp.var [comp.var ...]

Prints one JSON line: {"tool", "load_s", "simulate_s", "total_s", "steps", "samples"}.

Same work as the harness's run: the same package (same FMUs, parameters, connections), the same
communication step and stop time, every step recorded for the named variables.
- libcosim: from_ssp_file (load and instantiate) is timed as load; simulate_until is the stepping.
  Recording is libcosim's own buffered time-series observer (C++, a buffer of every step), not a
  Python loop, so libcosim is not charged for Python calls per step. Its fixed-step algorithm
  runs slaves on a thread pool; the caller may pin the process to one core (taskset) to compare
  per-core cost.
- FMPy: simulate_ssp does load, instantiation, stepping and recording (it records every
  connector every step) in one call: all of it is simulate_s, load_s is 0. Parameters are passed
  as in tests/python/run_fmpy_ssp.py (simulate_ssp does not apply the SSD's bindings itself).
"""
import json
import sys
import time


def run_libcosim(ssp, step, stop, names):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    steps = round(stop / step)
    t0 = time.perf_counter()
    execution = CosimExecution.from_ssp_file(ssp, step_size=round(step * 1e9))
    observer = CosimObserver.create_time_series(buffer_size=steps + 2)
    execution.add_observer(observer)
    refs = []
    for full in names:
        comp, var = full.split(".", 1)
        index = execution.slave_index_from_instance_name(comp)
        if index is None:
            sys.exit(f"libcosim: no component '{comp}' in {ssp}")
        match = [v for v in execution.slave_variables(index) if v.name.decode() == var]
        if not match:
            sys.exit(f"libcosim: component '{comp}' has no variable '{var}'")
        observer.start_time_series(index, match[0].reference, CosimVariableType.REAL)
        refs.append((index, match[0].reference))
    t1 = time.perf_counter()
    if not execution.simulate_until(round(stop * 1e9)):
        sys.exit("libcosim: simulate_until failed")
    t2 = time.perf_counter()
    # The recording must hold every step (else the comparison would not be the same work).
    index, ref = refs[0]
    got = observer.time_series_real_samples(index, ref, from_step=steps - 1, sample_count=2)
    return {"tool": "libcosim", "load_s": t1 - t0, "simulate_s": t2 - t1, "total_s": t2 - t0, "steps": steps, "last_sample": repr(got[-1])}


def run_fmpy(ssp, step, stop, names):
    import os
    from fmpy.ssp.ssd import read_ssd
    from fmpy.ssp.simulation import simulate_ssp

    # The parameters exactly as the interop test passes them (one definition, in the test's script).
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "python"))
    from run_fmpy_ssp import bound_parameters

    parameters = bound_parameters(read_ssd(ssp))
    t0 = time.perf_counter()
    result = simulate_ssp(ssp, stop_time=stop, step_size=step, parameter_set=parameters)
    t1 = time.perf_counter()
    missing = [n for n in names if n not in result.dtype.names]
    if missing:
        sys.exit(f"FMPy result has no column {missing}")
    return {"tool": "fmpy", "load_s": 0.0, "simulate_s": t1 - t0, "total_s": t1 - t0, "steps": len(result), "last_sample": repr(float(result[names[0]][-1]))}


def main():
    tool, ssp, step, stop, names = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5:]
    out = {"libcosim": run_libcosim, "fmpy": run_fmpy}[tool](ssp, step, stop, names)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
