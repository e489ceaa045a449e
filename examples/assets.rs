//! Writes the project's own assets: `assets/icon.png` (the window icon, drawn in code) and
//! `assets/projects/*.json` (example projects that open the built-in demos). The screenshots in
//! `assets/screenshots/` are made by the app itself: `bash assets/screenshots.sh`.
//!
//! ```text
//! cargo run --example assets
//! ```

#![allow(clippy::unwrap_used, clippy::expect_used)]

use hstmm::app::icon::{icon_rgba, ICON_PX};
use hstmm::demo::Demo;
use hstmm::editor::project::Project;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    std::fs::create_dir_all(root.join("projects"))?;
    let png = hstmm::app::png::encode_rgba(ICON_PX, ICON_PX, &icon_rgba(ICON_PX))
        .ok_or("the icon did not encode")?;
    std::fs::write(root.join("icon.png"), png)?;
    println!("wrote {}", root.join("icon.png").display());
    for demo in Demo::ALL.into_iter().filter(|d| d.is_written()) {
        let path = root.join("projects").join(format!("{}.json", demo.name()));
        Project::of_demo(&demo.prototypes()?).save(&path)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
