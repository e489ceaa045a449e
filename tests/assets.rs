//! The project's own assets are what its code makes: the icon as `app::icon` draws it, the
//! example projects as `Project::of_demo` makes them (`cargo run --example assets` writes both),
//! and every example project opens.

#![allow(clippy::unwrap_used, clippy::expect_used)]

#[cfg(feature = "gui")]
#[test]
fn the_icon_is_the_one_the_code_draws() {
    use hstmm::app::icon::{icon_rgba, ICON_PX};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/icon.png");
    let img = image::open(&path).unwrap().to_rgba8();
    assert_eq!((img.width(), img.height()), (ICON_PX, ICON_PX));
    assert_eq!(
        img.into_raw(),
        icon_rgba(ICON_PX),
        "assets/icon.png is stale: cargo run --example assets"
    );
    assert!(hstmm::app::icon::window_icon().is_some());
}

#[test]
fn the_example_projects_are_the_demos_and_open() {
    use hstmm::demo::Demo;
    use hstmm::editor::project::Project;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/projects");
    for demo in Demo::ALL.into_iter().filter(|d| d.is_written()) {
        let path = dir.join(format!("{}.json", demo.name()));
        let project = Project::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            project,
            Project::of_demo(&demo.prototypes().unwrap()),
            "{} is stale: cargo run --example assets",
            path.display()
        );
        for (i, entry) in project.prototypes.iter().enumerate() {
            assert!(project.resolve(i, &path).is_none(), "a built-in prototype");
            let built = hstmm::demo::prototype(&entry.path).unwrap();
            assert_eq!(built.motion.frame_count(), entry.frames);
        }
    }
}
