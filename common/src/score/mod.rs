//! What is read from a flown run: its summary, rescoring from the rows on disk,
//! which losses a law answers for, the (28) rotation, the plots' bounded trace.
//! May import every other room.

pub mod attribution;
pub mod classify;
pub mod crowding;
pub mod encounters;
pub mod plot_trace;
pub mod rescore;
pub mod rotation;
pub mod summary;
