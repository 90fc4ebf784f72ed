//! SI units used by the FMUs, as FMI BaseUnit exponents (kg, m, s, rad). A unit missing here is a
//! build-time error of the model description, never a silently undeclared unit.

pub type Exponents = [(&'static str, i32); 4];

pub fn base_units(unit: &str) -> Option<Exponents> {
    let e = |kg, m, s, rad| [("kg", kg), ("m", m), ("s", s), ("rad", rad)];
    Some(match unit {
        "m" => e(0, 1, 0, 0),
        "m/s" => e(0, 1, -1, 0),
        "m/s2" => e(0, 1, -2, 0),
        "rad" => e(0, 0, 0, 1),
        "rad/s" => e(0, 0, -1, 1),
        "rad/s2" => e(0, 0, -2, 1),
        "s" => e(0, 0, 1, 0),
        "1/m" => e(0, -1, 0, 0),
        "m3" => e(0, 3, 0, 0),
        "Hz" => e(0, 0, -1, 0),
        "kg" => e(1, 0, 0, 0),
        "kg.m" => e(1, 1, 0, 0),
        "kg.m2" => e(1, 2, 0, 0),
        "N" => e(1, 1, -2, 0),
        "N.m" => e(1, 2, -2, 0),
        "N/m" => e(1, 0, -2, 0),
        "N.s/m" => e(1, 0, -1, 0),
        "N.m/rad" => e(1, 2, -2, -1),
        "N.m.s/rad" => e(1, 2, -1, -1),
        "J" => e(1, 2, -2, 0),
        "W" => e(1, 2, -3, 0),
        _ => return None,
    })
}
