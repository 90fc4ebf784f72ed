"""Runs an SSP package with FMPy's `fmpy.ssp.simulate.simulate_ssp` and writes the recorded
connectors as CSV: time, then one column per "component.variable".

    python run_fmpy_ssp.py SYSTEM.ssp STEP STOP OUT.csv comp.var [comp.var ...]

What FMPy 0.3.32's simulate_ssp does, and what this script therefore does around it:
- it reads and XSD-validates SystemStructure.ssd and each referenced .ssv (read_ssd), but applies
  only the `parameter_set` argument, not the SSD's ParameterBindings: the script passes the
  bound parameter sets, with names prefixed by the component name as simulate_ssp expects;
- it ignores connection transformations: the script refuses a package that has one;
- it records only connectors (the exporter declares the system's recorded outputs as connectors);
- row k holds the values after the step from t_k to t_k+1 but is labelled t_k (the time is
  advanced after recording), and `time += step` accumulates rounding, so it may run one step
  more than STOP/STEP. The CSV keeps FMPy's labels; the caller relabels (t + STEP).
"""
import sys
import zipfile

from fmpy.ssp.ssd import Parameter, ParameterSet, find_components, read_ssd
from fmpy.ssp.simulation import simulate_ssp


def bound_parameters(ssd):
    """The SSD's parameter bindings as the `parameter_set` simulate_ssp applies (names prefixed by
    the component name)."""
    parameters = ParameterSet(name="bindings")
    for component in find_components(ssd.system):
        for binding in component.parameterBindings:
            for values in binding.parameterValues:
                for p in values.parameters:
                    q = Parameter(name=f"{component.name}.{p.name}")
                    q.type, q.unit = p.type, p.unit
                    # simulate_ssp's set_value tests Booleans with `value != 0.0`.
                    q.value = (p.value in ("true", "1")) if p.type == "Boolean" else p.value
                    parameters.parameters.append(q)
    return parameters


def main():
    ssp, step, stop, out_csv, names = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5:]
    ssd = read_ssd(ssp)  # validates against FMPy's copy of the SSP 1.0 schema

    # read_ssd looks for ssd:LinearTransformation; the schema's element is ssc:LinearTransformation.
    with zipfile.ZipFile(ssp) as z:
        text = z.read("SystemStructure.ssd").decode()
    if "LinearTransformation" in text:
        sys.exit("FMPy's simulate_ssp ignores connection transformations: this package has one")

    result = simulate_ssp(ssp, stop_time=stop, step_size=step, parameter_set=bound_parameters(ssd))
    missing = [n for n in names if n not in result.dtype.names]
    if missing:
        sys.exit(f"FMPy result has no column {missing}: it records connectors only; columns: {result.dtype.names}")
    with open(out_csv, "w") as f:
        f.write(",".join(["time"] + names) + "\n")
        for row in result:
            f.write(",".join(repr(float(row[n])) for n in ["time"] + names) + "\n")


if __name__ == "__main__":
    main()
