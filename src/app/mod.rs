//! The interactive pilot session: input mapping, the live simulation, plot histories, and
//! the eframe window with its panels (one struct per panel).

pub mod algorithms;
pub mod frame_stats;
pub mod history;
pub mod input;
pub mod joystick;
pub mod keyboard;
pub mod lane_edits;
pub mod metrics_table;
pub mod palette;
pub mod params_ui;
pub mod plot_range;
pub mod plots;
pub mod recordings;
pub mod rig_link;
pub mod rig_panel;
pub mod rig_view;
pub mod scripted_exit;
pub mod session;
pub mod settings;
pub mod side_panel;
pub mod source_picker;
pub mod status;
pub mod top_bar;
pub mod window;
