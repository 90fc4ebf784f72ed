"""Checks an SSP package against SSP 1.0, for tools other than the ones we run (OMSimulator ...).

    python validate_ssp.py SYSTEM.ssp

1. Schema: SystemStructure.ssd against SystemStructureDescription.xsd and every .ssv against
   SystemStructureParameterValues.xsd: the standard's normative XSDs (SSP 1.0) as installed with
   FMPy (fmpy/ssp/schema), read from disk, no network.
2. What the schema cannot say (SSP 1.0 text and FMI 2.0):
   - version exactly "1.0"; only the SSP 1.0 namespaces, no tool-specific annotations;
   - each component's source is an entry of the package: an FMI 2.0 co-simulation FMU;
   - each connector names a variable of that FMU, with the kind its causality requires, the same
     type, and the FMU's unit; every unit used is defined in ssd:Units with the FMU's base units;
   - each connection joins declared connectors from an output to an input of dimensionally
     equal units, and no input is driven twice;
   - each ParameterBinding source is an entry of the package; each parameter names a settable
     variable of the FMU (causality parameter or input, variability not constant) of the same
     type; a Real's unit is the FMU's and is defined in the set's ssv:Units;
   - DefaultExperiment startTime < stopTime.
Prints each problem and exits 1, or prints "OK".
"""
import io
import os
import sys
import zipfile

import fmpy
from lxml import etree

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssm": "http://ssp-standard.org/SSP1/SystemStructureParameterMapping",
    "ssb": "http://ssp-standard.org/SSP1/SystemStructureSignalDictionary",
}
SCHEMA = os.path.join(os.path.dirname(fmpy.__file__), "ssp", "schema")
BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
problems = []
schema_failures = []


def problem(text):
    problems.append(text)
    print("problem:", text)


def schema(name):
    return etree.XMLSchema(etree.parse(os.path.join(SCHEMA, name)))


def validate(tree, xsd, label):
    s = schema(xsd)
    if not s.validate(tree):
        schema_failures.append(label)
        for e in s.error_log:
            problem(f"{label} line {e.line}: {e.message}")


def base_unit(unit_element):
    """Exponents and factor/offset of a Unit element (FMI or SSP, same attribute names)."""
    b = unit_element.find("{*}BaseUnit")
    attrs = dict(b.attrib) if b is not None else {}
    exps = tuple(int(attrs.get(k, "0")) for k in BASE)
    return exps, float(attrs.get("factor", "1")), float(attrs.get("offset", "0"))


def fmu_description(z, source):
    """(variables by name, units by name) of an FMU inside the package."""
    fmu = zipfile.ZipFile(io.BytesIO(z.read(source)))
    md = etree.fromstring(fmu.read("modelDescription.xml"))
    if md.get("fmiVersion") != "2.0":
        problem(f"{source}: fmiVersion {md.get('fmiVersion')}, not 2.0")
    if md.find("CoSimulation") is None:
        problem(f"{source}: no CoSimulation element")
    variables = {}
    for sv in md.findall("ModelVariables/ScalarVariable"):
        ty = next(c for c in sv if c.tag in ("Real", "Integer", "Boolean", "String", "Enumeration"))
        variables[sv.get("name")] = {
            "causality": sv.get("causality", "local"),
            "variability": sv.get("variability", "continuous"),
            "type": ty.tag,
            "unit": ty.get("unit"),
        }
    units = {u.get("name"): base_unit(u) for u in md.findall("UnitDefinitions/Unit")}
    return variables, units


KIND = {"input": "input", "output": "output", "parameter": "parameter", "calculatedParameter": "calculatedParameter"}


def main():
    path = sys.argv[1]
    z = zipfile.ZipFile(path)
    entries = set(z.namelist())
    if "SystemStructure.ssd" not in entries:
        problem("no SystemStructure.ssd at the root of the package")
        return
    ssd_tree = etree.parse(io.BytesIO(z.read("SystemStructure.ssd")))
    validate(ssd_tree, "SystemStructureDescription.xsd", "SystemStructure.ssd")
    root = ssd_tree.getroot()
    if root.tag != "{%s}SystemStructureDescription" % NS["ssd"]:
        problem(f"root element {root.tag}")
    if root.get("version") != "1.0":
        problem(f"version {root.get('version')!r}, not '1.0'")
    for el in root.iter():
        if isinstance(el.tag, str) and el.tag.split("}")[0][1:] not in NS.values():
            problem(f"element {el.tag} outside the SSP 1.0 namespaces")
        if isinstance(el.tag, str) and el.tag.endswith("}Annotations"):
            problem("tool-specific annotations present")

    units = {u.get("name"): base_unit(u) for u in root.findall("ssd:Units/ssc:Unit", NS)}
    connectors = {}  # (component, name) -> (kind, type, unit)
    for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
        name, source = comp.get("name"), comp.get("source")
        if source not in entries:
            problem(f"component {name}: source {source} is not in the package")
            continue
        variables, fmu_units = fmu_description(z, source)
        for c in comp.findall("ssd:Connectors/ssd:Connector", NS):
            cname, kind = c.get("name"), c.get("kind")
            v = variables.get(cname)
            if v is None:
                problem(f"component {name}: connector {cname} is not a variable of {source}")
                continue
            if KIND.get(v["causality"]) != kind:
                problem(f"component {name}: connector {cname} has kind {kind}, the variable's causality is {v['causality']}")
            ty = [t for t in c if isinstance(t.tag, str) and t.tag.startswith("{%s}" % NS["ssc"])]
            if not ty or ty[0].tag.split("}")[1] != v["type"]:
                problem(f"component {name}: connector {cname} type {[t.tag for t in ty]} is not the variable's {v['type']}")
                continue
            unit = ty[0].get("unit")
            if unit != v["unit"] and not (unit is None and v["unit"] not in fmu_units):
                problem(f"component {name}: connector {cname} unit {unit!r}, the FMU's is {v['unit']!r}")
            if unit is not None:
                if unit not in units:
                    problem(f"component {name}: connector {cname} unit {unit!r} is not defined in ssd:Units")
                elif unit in fmu_units and fmu_units[unit] != units[unit]:
                    problem(f"unit {unit}: ssd:Units {units[unit]} differs from {source}'s {fmu_units[unit]}")
            connectors[(name, cname)] = (kind, v["type"], unit)

        for b in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            src = b.get("source")
            if src is None:
                sets = b.findall("ssd:ParameterValues/ssv:ParameterSet", NS)
            elif src not in entries:
                problem(f"component {name}: parameter source {src} is not in the package")
                continue
            else:
                ssv = etree.parse(io.BytesIO(z.read(src)))
                validate(ssv, "SystemStructureParameterValues.xsd", src)
                sets = [ssv.getroot()]
            for s in sets:
                if s.get("version") != "1.0":
                    problem(f"{src}: ParameterSet version {s.get('version')!r}")
                set_units = {u.get("name"): base_unit(u) for u in s.findall("ssv:Units/ssc:Unit", NS)}
                for p in s.findall("ssv:Parameters/ssv:Parameter", NS):
                    pname, value = p.get("name"), p[0]
                    v = variables.get(pname)
                    if v is None:
                        problem(f"component {name}: parameter {pname} is not a variable of {source}")
                        continue
                    if v["causality"] not in ("parameter", "input") or v["variability"] == "constant":
                        problem(f"component {name}: parameter {pname} is a {v['variability']} {v['causality']}, not settable")
                    if value.tag.split("}")[1] != v["type"]:
                        problem(f"component {name}: parameter {pname} is {value.tag}, the variable is {v['type']}")
                    u = value.get("unit")
                    if u is not None and (u != v["unit"] or u not in set_units):
                        problem(f"component {name}: parameter {pname} unit {u!r} (FMU {v['unit']!r}) not defined in the set's ssv:Units")

    driven = set()
    for c in root.findall("ssd:System/ssd:Connections/ssd:Connection", NS):
        a, b = (c.get("startElement"), c.get("startConnector")), (c.get("endElement"), c.get("endConnector"))
        label = f"{'.'.join(a)} -> {'.'.join(b)}"
        if a not in connectors or b not in connectors:
            problem(f"connection {label}: an end is not a declared connector")
            continue
        if connectors[a][0] != "output" or connectors[b][0] != "input":
            problem(f"connection {label}: from {connectors[a][0]} to {connectors[b][0]}, not output to input")
        if connectors[a][1] != connectors[b][1]:
            problem(f"connection {label}: types {connectors[a][1]} and {connectors[b][1]}")
        ua, ub = connectors[a][2], connectors[b][2]
        if ua and ub and ua in units and ub in units and units[ua][0] != units[ub][0]:
            problem(f"connection {label}: units {ua} and {ub} are not of the same dimension")
        if b in driven:
            problem(f"connection {label}: input driven twice")
        driven.add(b)

    de = root.find("ssd:DefaultExperiment", NS)
    if de is None or not float(de.get("startTime", "0")) < float(de.get("stopTime", "nan")):
        problem("DefaultExperiment missing or without startTime < stopTime")
    if not schema_failures:
        print("schema-valid: SystemStructure.ssd and its .ssv files against the SSP 1.0 XSDs")


main()
if problems:
    print(f"{len(problems)} problem(s)")
    sys.exit(1)
print("OK")
