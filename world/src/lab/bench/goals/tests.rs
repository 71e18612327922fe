//! The goals' verdicts and sentences, computed from rows made up to sit on either side of each goal.

use super::*;

fn lockstep(agents: u32, delayed: bool, run_rate: f64, tight_floor_rate: f64, unix_rate: f64) -> LockstepRow {
    LockstepRow::of_rates(agents, delayed, [run_rate, run_rate, tight_floor_rate, unix_rate, tight_floor_rate])
}

#[test]
fn the_tight_floor_goal_is_met_at_one_and_fails_the_bench_only_below_its_tolerance() {
    let mut rows = vec![lockstep(3, true, 10.0, 100.0, 10.0), lockstep(30, true, 120.0, 100.0, 120.0)];
    rows.push(lockstep(100, false, 101.0, 100.0, 101.0));
    let goal = tight_floor(&rows).unwrap();
    assert!(goal.met && !goal.fails, "{goal:?}");
    assert!(goal.sentence().contains(": met (lowest 1.01×, 100 agents zero delay)"), "{}", goal.sentence());
    rows.push(lockstep(100, true, 96.0, 100.0, 96.0));
    let goal = tight_floor(&rows).unwrap();
    assert!(!goal.met && !goal.fails, "not met, within the tolerance: {goal:?}");
    rows.push(lockstep(30, false, 94.0, 100.0, 94.0));
    let goal = tight_floor(&rows).unwrap();
    assert!(goal.fails && !goal.check().0, "{goal:?}");
    assert!(goal.check().1.contains("lowest 0.94×, 30 agents zero delay"), "{:?}", goal.check());
    assert_eq!(tight_floor(&rows[..1]), None, "no claim without the goal's sizes");
}

#[test]
fn the_socket_goal_is_the_socket_run_over_the_tcp_tight_floor_at_100_agents() {
    let rows = [lockstep(30, false, 100.0, 100.0, 10.0), lockstep(100, true, 100.0, 100.0, 131.0)];
    let goal = socket(&rows).unwrap();
    assert!(goal.met, "{goal:?}");
    assert!(goal.sentence().contains("met (lowest 1.31×, 100 agents one-tick delay)"), "{}", goal.sentence());
    let rows = [lockstep(100, true, 100.0, 100.0, 131.0), lockstep(100, false, 100.0, 100.0, 129.0)];
    assert!(socket(&rows).unwrap().fails);
    assert_eq!(socket(&rows[..0]), None);
}

#[test]
fn the_socket_floor_sentence_says_when_the_socket_itself_is_below_the_goal() {
    let with_floor = |unix_tight: f64| {
        let mut r = lockstep(100, false, 100.0, 200.0, 150.0);
        r.unix_tight_floor_rate = unix_tight;
        r
    };
    let rows = [lockstep(30, false, 1.0, 1.0, 1.0), with_floor(210.0), with_floor(250.0)];
    let low = socket_floor(&rows).unwrap();
    assert!(
        low.contains("is 1.05× to 1.25× the loopback TCP tight floor at 100 agents: below the goal's 1.3× itself"),
        "{low}"
    );
    let rows = [with_floor(210.0), with_floor(270.0)];
    let room = socket_floor(&rows).unwrap();
    assert!(room.contains("1.05× to 1.35×") && room.contains("at or above the goal's 1.3× itself"), "{room}");
    assert_eq!(socket_floor(&rows[..0]), None);
}

fn speed(policy: PolicyName, n: u32, seconds: f64) -> SpeedRow {
    SpeedRow { policy, n, vehicle_ticks: u64::from(n) * 1000, seconds, all_pairs_rate: None, threads_rate: None }
}

#[test]
fn the_law_goals_are_stated_from_each_laws_own_rows() {
    let mut rows = vec![
        speed(PolicyName::Paper, 100, 0.1),
        speed(PolicyName::Paper, 1000, 0.9),
        speed(PolicyName::Paper, 10_000, 14.0),
        speed(PolicyName::Cone, 100, 0.5),
        speed(PolicyName::Cone, 1000, 4.0),
        speed(PolicyName::Cone, 10_000, 30.0),
    ];
    let rate = law_rate(&rows).unwrap();
    assert!(rate.fails && rate.figure == "slowest `cone` at 250000", "{rate:?}");
    assert_eq!(against_paper(&rows).unwrap(), "Against the paper law at N = 1000: `paper` 1.00×, `cone` 0.23×.");
    rows[4].seconds = 0.99;
    assert!(law_rate(&rows).unwrap().met);
    let flat_goal = flat(&rows).unwrap();
    assert!(
        flat_goal.sentence().contains(": met (largest `paper` 1.40×; `paper` 1.40×, `cone` 0.60×)"),
        "{flat_goal:?}"
    );
    rows[2].seconds = 16.0;
    assert!(flat(&rows).unwrap().sentence().contains(": not met (largest `paper` 1.60×"));
    assert_eq!(flat(&rows[..2]), None, "no claim without N = 10000");
    assert_eq!(law_rate(&rows[..1]), None, "no claim without N = 1000");
}

#[test]
fn the_write_goal_is_stated_at_its_size_only() {
    let row = |n, with_folder| WriteRow { n, ticks: 500, repeats: 2, loop_only: 0.4, with_folder, finish: 1.0 };
    let goal = write(&row(1000, 0.56)).unwrap();
    assert!(goal.sentence().contains("at most 50 % to the loop at 1000 vehicles: met (40 %)"), "{goal:?}");
    assert!(write(&row(1000, 0.64)).unwrap().sentence().contains(": not met (60 %)"));
    assert_eq!(write(&row(300, 0.56)), None, "no claim where the goal was not set");
}

fn fleet(agents: u32, joined_seconds: f64, rss_max_mb: f64) -> FleetRow {
    FleetRow {
        agents,
        ticks: 200,
        joined_seconds,
        tick_rate: 7.0,
        rss_max_mb,
        private_max_mb: 1.5,
        threads_max: 4,
        samples: 10,
    }
}

#[test]
fn the_fleet_goals_are_stated_from_the_rows_at_their_sizes_only() {
    let goals = fleets(&[fleet(100, 0.5, 20.0), fleet(300, 2.5, 13.0), fleet(1000, 9.9, 12.5)]);
    let sentences: Vec<String> = goals.iter().map(Goal::sentence).collect();
    assert_eq!(sentences.len(), 3, "{sentences:?}");
    assert!(sentences[0].contains("300 agents joined within 2 s: not met (2.50 s)"), "{sentences:?}");
    assert!(sentences[1].contains("1000 agents joined within 10 s: met (9.90 s)"), "{sentences:?}");
    assert!(sentences[2].contains("at 1000 agents: not met (12.5 MB"), "{sentences:?}");
    assert_eq!(goals.iter().map(|g| g.check().0).collect::<Vec<_>>(), [false, true, false]);
    assert!(fleets(&[fleet(100, 50.0, 100.0)]).is_empty());
}

#[test]
fn the_threads_sentence_is_each_laws_threaded_rate_over_its_own_at_1000() {
    let mut rows = vec![speed(PolicyName::Paper, 1000, 1.0), speed(PolicyName::Cone, 1000, 4.0)];
    assert_eq!(on_threads(&rows), None, "no threaded rows: no sentence");
    // Paper: 1e6 vehicle-ticks/s on one thread, 0.8e6 on two; cone 0.25e6 and 0.375e6.
    rows[0].threads_rate = Some((2, 800_000.0));
    rows[1].threads_rate = Some((2, 375_000.0));
    assert_eq!(
        on_threads(&rows).unwrap(),
        "On 2 threads (`sim --threads 2`) against one, at N = 1000: `paper` 0.80×, `cone` 1.50×."
    );
}
