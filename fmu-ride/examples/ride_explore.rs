use fmu_ride::{analysis::Vehicle, assembly::Variant, params::Machine};
fn main() {
    for mach in Machine::all() {
        for v in [Variant::Dof2, Variant::Dof7, Variant::Dof12] {
            let veh = Vehicle::for_machine(mach, v).unwrap();
            println!("{:?} {:?}", mach, v);
            for m in veh.modes().unwrap() {
                let e: Vec<String> = veh.model.coords.iter().zip(&m.energy).map(|(c, e)| format!("{}:{:.2}", c.name(), e)).collect();
                println!("  f_n {:7.3} f_d {:7.3} zeta {:.3} dom {:6} {}", m.f_n, m.f_d, m.zeta, m.dominant.name(), e.join(" "));
            }
        }
    }
}
