//! Every WGSL shader in `shaders/` parses and validates with naga (no GPU needed).

#![allow(clippy::unwrap_used, clippy::expect_used)]

#[test]
fn every_shader_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let source = std::fs::read_to_string(&path).unwrap();
        let module = naga::front::wgsl::parse_str(&source)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
        count += 1;
    }
    assert!(count >= 2, "found {count} shaders");
}

/// Size of the WGSL struct `name` in the shader `source`.
#[cfg(feature = "gui")]
fn struct_size(source: &str, name: &str) -> usize {
    let module = naga::front::wgsl::parse_str(source).unwrap();
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, _) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name} in the shader"));
    layouter[handle].size as usize
}

/// The `#[repr(C)]` types the renderer uploads have the sizes of their WGSL structs.
#[cfg(feature = "gui")]
#[test]
fn uniform_and_vertex_types_match_the_shader() {
    let lines = include_str!("../shaders/lines.wgsl");
    assert_eq!(
        struct_size(lines, "Globals"),
        std::mem::size_of::<hstmm::app::renderer::Globals>()
    );
    // Segment is a vertex input: its attributes are packed as the Rust struct is.
    assert_eq!(std::mem::size_of::<hstmm::app::renderer::Segment>(), 48);
    assert_eq!(struct_size(lines, "Segment"), 48);
}

/// The soft painter's uniform matches `ui_mesh.wgsl`, and its vertex has egui's layout
/// (position and uv as f32 pairs, colour as four bytes), the attributes its pipeline declares.
#[cfg(feature = "gui")]
#[test]
fn soft_painter_types_match_the_shader() {
    use hstmm::app::soft_paint::{UiGlobals, UiVertex};
    let ui_mesh = include_str!("../shaders/ui_mesh.wgsl");
    assert_eq!(
        struct_size(ui_mesh, "Globals"),
        std::mem::size_of::<UiGlobals>()
    );
    assert_eq!(std::mem::size_of::<UiVertex>(), 20);
    assert_eq!(
        std::mem::size_of::<UiVertex>(),
        std::mem::size_of::<eframe::egui::epaint::Vertex>()
    );
}
