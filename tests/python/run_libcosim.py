"""Runs an SSP package with libcosim (the libcosimpy wheel, which ships libcosimc) and writes the
recorded variables as CSV: time, then one column per "component.variable".

    python run_libcosim.py SYSTEM.ssp STEP STOP OUT.csv comp.var [comp.var ...]

libcosim's SSP loader needs the communication step given (SSP 1.0 has no place for it), in
nanoseconds. Rows are the values after each step, labelled with the time at the end of the step
(libcosim's own time), so row k is t = k * STEP, k = 1 .. STOP/STEP.

libcosim only logs a warning when a parameter of an SSV file does not match a variable (the
standard allows ignoring them); this script reads every bound parameter back after the run and
fails if libcosim did not apply it, so a wrong name cannot pass silently.
"""
import sys
import zipfile
import xml.etree.ElementTree as ET

from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}


def bound_parameters(ssp):
    """(component, name, type, value text) of every parameter in the SSD's bindings."""
    out = []
    with zipfile.ZipFile(ssp) as z:
        ssd = ET.fromstring(z.read("SystemStructure.ssd"))
        for comp in ssd.findall("ssd:System/ssd:Elements/ssd:Component", NS):
            for b in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
                source = b.get("source")
                sets = [ET.fromstring(z.read(source))] if source else b.findall("ssd:ParameterValues/ssv:ParameterSet", NS)
                for s in sets:
                    for p in s.findall("ssv:Parameters/ssv:Parameter", NS):
                        value = list(p)[0]
                        out.append((comp.get("name"), p.get("name"), value.tag.split("}")[1], value.get("value")))
    return out


def main():
    ssp, step, stop, out_csv, names = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5:]
    log_output_level(CosimLogLevel.WARNING)
    step_ns = round(step * 1e9)
    execution = CosimExecution.from_ssp_file(ssp, step_size=step_ns)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)

    def locate(full):
        comp, var = full.split(".", 1)
        index = execution.slave_index_from_instance_name(comp)
        if index is None:
            sys.exit(f"libcosim: no component '{comp}' in {ssp}")
        for v in execution.slave_variables(index):
            if v.name.decode() == var:
                return index, v.reference, CosimVariableType(v.type)
        sys.exit(f"libcosim: component '{comp}' has no variable '{var}'")

    columns = [locate(n) for n in names]
    steps = round(stop / step)
    rows = []
    for k in range(1, steps + 1):
        if not execution.step():
            sys.exit(f"libcosim: step {k} (t = {k * step} s) failed")
        row = [k * step]
        for index, ref, ty in columns:
            if ty == CosimVariableType.REAL:
                row.append(observer.last_real_values(index, [ref])[0])
            elif ty == CosimVariableType.INTEGER:
                row.append(float(observer.last_integer_values(index, [ref])[0]))
            else:
                row.append(float(observer.last_boolean_values(index, [ref])[0]))
        rows.append(row)

    # Every bound parameter must have reached its FMU.
    for comp, name, ty, text in bound_parameters(ssp):
        index, ref, vty = locate(f"{comp}.{name}")
        if ty == "Real":
            got, want = observer.last_real_values(index, [ref])[0], float(text)
        elif ty == "Integer":
            got, want = observer.last_integer_values(index, [ref])[0], int(text)
        elif ty == "Boolean":
            got, want = observer.last_boolean_values(index, [ref])[0], text in ("true", "1")
        else:
            continue
        if got != want:
            sys.exit(f"libcosim did not apply parameter {comp}.{name}: SSV value {text}, FMU has {got}")

    with open(out_csv, "w") as f:
        f.write(",".join(["time"] + names) + "\n")
        for r in rows:
            f.write(",".join(repr(x) for x in r) + "\n")


if __name__ == "__main__":
    main()
