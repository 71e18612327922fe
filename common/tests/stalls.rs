//! `cone` beside an intruder that flies about as fast on about its course
//! (docs/MODEL.md §9, step 5's plan): before the plan, step 5's edge of the
//! cone was the intruder's own course, the vehicle flew beside it past its
//! goal and never arrived (the training draws `train-intruder-70` and
//! `train-intruder-86`, at every delay within the budget).

use uavca_common::engine::flight::Flight;
use uavca_common::model::scenario::{Override, Scenario};

/// One vehicle and one intruder, each `[start, goal]`, the intruder at `speed`.
fn case(vehicle: [[f64; 2]; 2], intruder: [[f64; 2]; 2], speed: f64) -> Scenario {
    let text = format!(
        "name = \"beside\"\n[sim]\ndt = 0.01\nduration = 7.12\n[params]\npolicy = \"cone\"\n\
         [[vehicles]]\nid = 0\nstart = {:?}\ngoal = {:?}\n\
         [[intruders]]\nstart = {:?}\ngoal = {:?}\nspeed = {speed:?}\n",
        vehicle[0], vehicle[1], intruder[0], intruder[1]
    );
    Scenario::parse(&text, &[]).unwrap().0
}

#[test]
fn cone_arrives_past_an_intruder_flying_beside_it() {
    let cases = [
        (
            "train-intruder-70",
            case(
                [[-7.026133811737385, 3.8253684344858465], [7.026133811737385, -3.8253684344858465]],
                [[-8.882203284370833, -1.7123194672380344], [14.680411343849366, 2.0790056223225912]],
                5.552166669664056,
            ),
        ),
        (
            "train-intruder-86",
            case(
                [[7.399767794938973, -3.040302054234744], [-7.399767794938973, 3.040302054234744]],
                [[4.395556696759317, -7.880391697505457], [-5.9638357774204245, 12.821297314099661]],
                5.615522876711626,
            ),
        ),
    ];
    for (name, s) in &cases {
        for delay in [0.0, 0.02, 0.04, 0.06] {
            for compensate in [false, true] {
                let o = [Override::set("link.delay", delay), Override::set("params.compensate", compensate)];
                let core = Flight::new(&s.with(&o).unwrap()).in_process().unwrap();
                let m = core.metrics();
                let v = m.vehicle(0).expect("vehicle 0 is scored");
                eprintln!(
                    "RESULT {name} delay {delay} compensate {compensate}: arrived {}, path ratio {:.3}, min separation {:.3}",
                    v.arrived,
                    v.path_ratio,
                    m.min_separation
                );
                assert!(v.arrived, "{name} delay {delay} compensate {compensate}: vehicle 0 did not arrive");
                assert!(m.min_separation >= 1.0, "{name} delay {delay}: min separation {}", m.min_separation);
            }
        }
    }
}
