//! `uavca-world run` and `serve`: the world with agent processes over Zenoh.

use crate::run_folder::mcap::McapSpec;
use crate::run_folder::output::{RunFolder, RunOutput};
use crate::runtime::net_world::{Attach, WorldNet};
use crate::runtime::procs::Agents;
use crate::runtime::ros2::{Ros2Bridge, Ros2Target, WithRos2};
use crate::runtime::security::Security;
use crate::runtime::zenoh_transport::ZenohTransport;
use anyhow::{anyhow, Result};
use std::path::Path;
use std::time::{Duration, Instant};
use uavca_common::engine::flight::Flight;
use uavca_common::engine::link::nanos;
use uavca_common::model::scenario::{Clock, LinkMode};
use uavca_common::proto::acl::{access_control, WorldSeat};
use uavca_common::proto::keys::Keys;
use uavca_common::score::summary::Engine;
use uavca_common::Scenario;
use uavca_net::{self as net, Who};

/// How a distributed run is set up.
pub struct RunSetup<'a> {
    pub run: String,
    pub attach: Attach,
    /// `Some`: spawn one agent per vehicle from this binary (`run`); `None`: wait for agents started elsewhere (`serve`).
    pub spawn: Option<&'a Path>,
    pub join_timeout: Duration,
    pub tick_timeout: Duration,
    /// Where to write the MCAP log (default: `run.mcap` in the run folder), and its profile.
    pub mcap: McapSpec,
    /// Publish the run to ROS 2 over rmw_zenoh (`--ros2`).
    pub ros2: Option<Ros2Target>,
    pub security: Security,
}

/// The world's session options: TLS, and the run's access control when the
/// world's own router enforces it (someone else's router enforces its own).
fn world_options(scenario: &Scenario, setup: &RunSetup<'_>) -> Result<net::SessionOptions> {
    let keys = Keys::new(&setup.run)?;
    let direct = scenario.link.mode == LinkMode::Direct;
    let acl = match &setup.attach {
        Attach::Listen(_) => Some(access_control(&keys, &scenario.vehicle_ids(), direct, WorldSeat::Embedded)),
        Attach::Connect(_) => None,
    };
    setup.security.options(Who::World, acl)
}

/// `run`: one agent process per vehicle; `serve`: none, with the line that
/// tells a user how to start them elsewhere.
fn start_agents(scenario: &Scenario, setup: &RunSetup<'_>) -> Result<Option<Agents>> {
    let endpoint = setup.attach.agent_endpoint();
    match setup.spawn {
        Some(bin) => {
            Ok(Some(Agents::spawn(bin, &scenario.vehicle_ids(), &setup.security.agent_args(&endpoint, &setup.run))?))
        }
        None => {
            eprintln!(
                "serving run {} at {endpoint}: waiting for vehicle(s) {:?} (uavca-agent --id N --connect {endpoint} --run {})",
                setup.run,
                scenario.vehicle_ids(),
                setup.run
            );
            Ok(None)
        }
    }
}

/// Flies the scenario with agent processes and writes the run folder into `dir`.
pub fn fly_distributed(scenario: &Scenario, dir: &Path, setup: RunSetup<'_>) -> Result<RunOutput> {
    let began = Instant::now();
    let options = world_options(scenario, &setup)?;
    // The ROS side first: a missing router is refused before any agent starts.
    let wall_stamps = scenario.sim.clock == Clock::Realtime;
    let mut bridge = setup
        .ros2
        .as_ref()
        .map(|t| Ros2Bridge::open(t, &setup.run, &scenario.vehicle_ids(), wall_stamps))
        .transpose()?;
    let mut net = WorldNet::open(scenario, &setup.run, setup.attach.clone(), &options)?;
    let mut agents = start_agents(scenario, &setup)?;
    let flight = Flight::new(scenario).phase_timeout(nanos(setup.tick_timeout.as_secs_f64()));
    let mut core = flight.world();
    let deadline = Instant::now() + setup.join_timeout;
    net.wait_roster(deadline, core.drops_mut(), || agents.as_mut().map_or(Ok(()), |a| a.check()))?;
    let joined = began.elapsed().as_secs_f64();
    tracing::info!(run = setup.run, joined_seconds = joined, "roster complete; starting");
    let mut folder = RunFolder::create(dir, scenario, &setup.mcap)?;
    let started = Instant::now();
    let mut transport = ZenohTransport::new(&mut net);
    let flown = match bridge.as_mut() {
        Some(bridge) => flight.run(&mut core, &mut transport, &mut WithRos2 { folder: &mut folder, bridge }),
        None => flight.run(&mut core, &mut transport, &mut folder),
    };
    let wall = started.elapsed().as_secs_f64();
    // Tell the agents, whatever happened; an aborted run still says goodbye.
    let ended = net.end_run();
    if let Err(e) = flown {
        folder.abandon(&mut core, Engine::Run, wall, &e);
        return Err(anyhow!("{e}"));
    }
    ended?;
    if let Some(a) = agents.take() {
        let failed = a.finish(Duration::from_secs(10));
        if !failed.is_empty() {
            tracing::warn!("agents of vehicles {failed:?} did not exit cleanly");
        }
    }
    Ok(RunOutput { joined_seconds: Some(joined), ..folder.finish(&mut core, Engine::Run, wall)? })
}
