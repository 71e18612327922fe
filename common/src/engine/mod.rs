//! The machinery that flies a scenario: the one tick loop, the world's truth
//! and books, the link model, the agent's core around its pilot, the in-process
//! fleet on a virtual clock. Imports the rooms below it: model, proto, record.

pub mod agent_core;
pub mod flight;
pub mod link;
pub mod pilot;
pub mod tick_loop;
pub mod virtual_fleet;
pub mod world_core;
