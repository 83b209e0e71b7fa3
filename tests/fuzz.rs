#[test]
fn spans() {
    for text in ["description = \"x\"\n[vehicle]\nsprung_mass_empty_kg = 1\n", "[vehicle]\nsprung_mass_empty_kg = 1\nsprung_mass_full_kg = 1\nunsprung_mass_kg = 1\ntire_stiffness_n_per_mm = 1\n", "", "name=\"x\"\n[road]\nsegments=[{grade=\"A\"}]", "name=\"x\"\n[[road.segments]]\ngrade=\"A\"\n"] {
        let r: Result<suspviz::scenario::raw::RawScenario, _> = toml::from_str(text);
        let e = r.unwrap_err();
        println!("len {} err span {:?} msg {}", text.len(), e.span(), e.message());
    }
}
