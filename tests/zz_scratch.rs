use rerun::external::re_sdk_types::blueprint::archetypes as bpa;
use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use rerun::{Scalars, SeriesLines, SeriesPoints, TimeColumn};

fn uuid(name: &str) -> [u8; 16] {
    let mut h1: u64 = 0xcbf29ce484222325; let mut h2: u64 = 0x84222325cbf29ce4;
    for b in name.bytes() { h1 = (h1 ^ b as u64).wrapping_mul(0x100000001b3); h2 = (h2 ^ b as u64).wrapping_mul(0x100000001b3).rotate_left(7); }
    let mut o = [0u8; 16]; o[..8].copy_from_slice(&h1.to_be_bytes()); o[8..].copy_from_slice(&h2.to_be_bytes()); o
}
fn us(b: [u8; 16]) -> String {
    let hx: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!("{}-{}-{}-{}-{}", &hx[0..8], &hx[8..12], &hx[12..16], &hx[16..20], &hx[20..32])
}

#[test]
fn scratch() -> anyhow::Result<()> {
    let app = "scratch3";
    let (bp, storage) = rerun::RecordingStreamBuilder::new(app).recording_id("bp-fixed").blueprint().memory()?;
    bp.set_time_sequence("blueprint", 0);
    let views = [("m1 multi plain", "/m1"), ("m4 single big x", "/m4"), ("s1 single", "/s1"), ("m3 multi big x", "/m3")];
    let mut ids = vec![];
    for (name, origin) in views {
        let id = us(uuid(name));
        bp.log(format!("view/{id}/ViewContents"), &bpa::ViewContents::new([bpc::QueryExpression("$origin/**".into())]))?;
        bp.log(format!("view/{id}"), &bpa::ViewBlueprint::new(bpc::ViewClass("TimeSeries".into())).with_display_name(name).with_space_origin(origin))?;
        ids.push(format!("view/{id}"));
    }
    let g = uuid("grid");
    bp.log(format!("container/{}", us(g)), &bpa::ContainerBlueprint::new(bpc::ContainerKind::Grid).with_contents(ids))?;
    bp.log("viewport", &bpa::ViewportBlueprint::new().with_root_container(bpc::RootContainer(rerun::external::re_sdk_types::datatypes::Uuid { bytes: g }))
        .with_auto_layout(false).with_auto_views(false))?;
    bp.log("time_panel", &bpa::TimePanelBlueprint::new().with_timeline("x").with_state(bpc::PanelState::Collapsed))?;
    bp.log("blueprint_panel", &bpa::PanelBlueprint::new().with_state(bpc::PanelState::Collapsed))?;
    bp.log("selection_panel", &bpa::PanelBlueprint::new().with_state(bpc::PanelState::Collapsed))?;
    bp.flush_blocking()?;
    let msgs: Vec<LogMsg> = storage.take();
    let bp_id = msgs.iter().find_map(|m| if let LogMsg::SetStoreInfo(i) = m { Some(i.info.store_id.clone()) } else { None }).unwrap();
    drop(bp);
    let rec = rerun::RecordingStreamBuilder::new(app).recording_id("fixed-rec").send_properties(true).save("/tmp/rrx/c.rrd")?;
    rec.send_blueprint(msgs, BlueprintActivationCommand { blueprint_id: bp_id, make_active: true, make_default: true });
    let x: Vec<i64> = (0..=40).collect();
    let n = x.len();
    let v2: Vec<f64> = x.iter().flat_map(|&x| [(x as f64 / 5.0).cos(), (x as f64 / 5.0).sin()]).collect();
    rec.send_columns("/m1", [TimeColumn::new_sequence("x", x.clone())], Scalars::new(v2.clone()).columns(std::iter::repeat_n(2, n))?)?;
    rec.send_columns("/m2", [TimeColumn::new_sequence("x", x.clone())], Scalars::new(v2.clone()).columns(std::iter::repeat_n(2, n))?)?;
    rec.log_static("/m2", &SeriesLines::new().with_names(["cos", "sin"]).with_colors([[255,0,0],[0,128,255]]))?;
    rec.log_static("/m2", &SeriesPoints::new().with_names(["cos", "sin"]).with_colors([[255,0,0],[0,128,255]]).with_markers([rerun::components::MarkerShape::Circle; 2]))?;
    rec.send_columns("/s1", [TimeColumn::new_sequence("x", x.clone())], Scalars::new(v2.iter().step_by(2).copied().collect::<Vec<_>>()).columns_of_unit_batches()?)?;
    let xb: Vec<i64> = x.iter().map(|x| 20000 + x * 1000).collect();
    rec.send_columns("/m3", [TimeColumn::new_sequence("x", xb)], Scalars::new(v2.clone()).columns(std::iter::repeat_n(2, n))?)?;
    let xc: Vec<i64> = x.iter().map(|x| 600 + x * 100).collect();
    rec.send_columns("/m4", [TimeColumn::new_sequence("x", xc)], Scalars::new(v2.iter().step_by(2).copied().collect::<Vec<_>>()).columns_of_unit_batches()?)?;
    rec.flush_blocking()?;
    Ok(())
}
