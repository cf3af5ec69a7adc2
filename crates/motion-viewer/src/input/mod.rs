//! Getting poses in: reading files off the UI thread, watching them for changes, and
//! the native file dialogs.

pub mod dialog;
pub mod load;
pub mod watch;
