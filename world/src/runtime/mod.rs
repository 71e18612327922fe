//! The distributed runtime: the world's Zenoh session and router, the manifest,
//! presence and admission, the Zenoh `Transport` of the tick loop, the agent
//! processes it spawns, and security (certificates, TLS, access rules).

pub mod acl;
pub mod certs;
pub mod distributed;
pub mod fd_limit;
pub mod net_world;
pub mod presence;
pub mod private;
pub mod procs;
pub mod ros2;
pub mod router;
pub mod security;
pub mod zenoh_transport;
