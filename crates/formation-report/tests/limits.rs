//! Runs of robots with bodies: the body columns and the `limits` object load,
//! the body figures are drawn (and only for such runs), and the report shows
//! the limits.

mod common;
mod outputs;
mod robots;

use formation::io::output::Columns;
use formation::metrics::summary::{LimitsSummary, RobotLimits};
use formation::model::body::Body;
use formation_report::data::{Interval, Line, RunData, set_intervals};
use formation_report::figures::{Format, SvgFigure, draw_run, run_svgs};
use formation_report::report::run_report;
use outputs::{PAPER, columns};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The leader and follower 3 with torque-level dynamics, follower 1 with
/// wheels and caps only, follower 2 the ideal unicycle.
fn mixed() -> Vec<Body> {
    vec![
        robots::turtlebot(true),
        robots::turtlebot(false),
        Body::UNICYCLE,
        robots::turtlebot(true),
    ]
}

/// `line`, every row kept, is the column `name`.
fn assert_column(line: &Line, table: &BTreeMap<String, Vec<f64>>, name: &str) {
    assert_eq!(&line.t, &table["t"], "{name}: times");
    assert_eq!(&line.v, &table[name], "{name}");
}

fn names(svgs: &[SvgFigure]) -> Vec<&str> {
    svgs.iter().map(|f| f.name.as_str()).collect()
}

fn svg<'a>(svgs: &'a [SvgFigure], name: &str) -> &'a str {
    &svgs.iter().find(|f| f.name == name).unwrap().svg
}

/// The texts of an SVG document.
fn texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_owned())
        .collect()
}

/// The `rect` elements of an SVG filled with `fill` at `opacity`.
fn rects(svg: &str, fill: &str, opacity: &str) -> usize {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| {
            n.has_tag_name("rect")
                && n.attribute("fill") == Some(fill)
                && n.attribute("opacity") == Some(opacity)
        })
        .count()
}

#[test]
fn a_run_with_bodies_loads_its_body_columns_and_limits() {
    let dir = common::scratch("limits-load");
    let folder = robots::run(&dir, "bodies", 30.0, &mixed(), &Columns::Full);
    let run = RunData::load(&folder).unwrap();
    let table = columns(&folder);
    assert_eq!(run.rows, 601);
    // The ideal follower 2 has no body columns.
    let robots: Vec<usize> = run.bodies.iter().map(|b| b.robot).collect();
    assert_eq!(robots, [0, 1, 3]);
    assert!(run.body(2).is_none());
    let shape: Vec<(bool, bool)> = run
        .bodies
        .iter()
        .map(|b| (b.wheels.is_some(), b.torques.is_some()))
        .collect();
    assert_eq!(shape, [(true, true), (true, false), (true, true)]);
    // 601 rows are fewer than the buckets: every row is kept, as written.
    for body in &run.bodies {
        let k = body.robot;
        assert_column(&body.v_cmd, &table, &format!("r{k}_v_cmd"));
        assert_column(&body.omega_cmd, &table, &format!("r{k}_omega_cmd"));
        let [right, left] = body.wheels.as_ref().unwrap();
        assert_column(right, &table, &format!("r{k}_wheel_right"));
        assert_column(left, &table, &format!("r{k}_wheel_left"));
        if let Some([right, left]) = &body.torques {
            assert_column(right, &table, &format!("r{k}_torque_right"));
            assert_column(left, &table, &format!("r{k}_torque_left"));
        }
        // The saturated intervals, from the column by hand: a row's flag holds
        // until the next row.
        let flags = &table[&format!("r{k}_saturated")];
        let t = &table["t"];
        let mut expected = Vec::new();
        for (i, &flag) in flags.iter().enumerate() {
            let before = i > 0 && flags[i - 1] == 1.0;
            if flag == 1.0 && !before {
                expected.push(Interval {
                    start: t[i],
                    end: None,
                });
            }
            if flag == 0.0 && before {
                expected.last_mut().unwrap().end = Some(t[i]);
            }
        }
        assert_eq!(body.saturated, expected, "robot {k}");
        assert_eq!(
            body.saturated_rows,
            flags.iter().filter(|&&f| f == 1.0).count()
        );
    }
    // The followers far from their formation points are held back at first.
    assert!(run.body(1).unwrap().saturated_rows > 0);
    // The robots moved at `rk_v`, which the velocity lines hold.
    assert_column(&run.follower_v[0], &table, "r1_v");

    // `limits`, as summary.json holds it.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
            .unwrap();
    let limits = run.summary.limits.as_ref().expect("a limits object");
    assert_eq!(limits.robots_with_limits, 3);
    assert_eq!(json["limits"]["robots_with_limits"], 3);
    let per = limits.per_robot.as_ref().unwrap();
    let listed: Vec<&str> = per.iter().map(|r| r.robot.as_str()).collect();
    assert_eq!(listed, ["leader", "follower 1", "follower 3"]);
    assert_eq!(
        run.robot_limits(3).unwrap().max_wheel_speed,
        json["limits"]["per_robot"][2]["max_wheel_speed"].as_f64()
    );
    assert_eq!(run.wheel_speed_limit(1), Some(6.67));
    assert_eq!(run.torque_limit(3), Some(1.4));
    assert_eq!(run.torque_limit(1), None);
    assert!(run.robot_limits(2).is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_aggregate_run_loads_the_bodies_of_the_robots_it_writes() {
    let dir = common::scratch("limits-aggregate");
    let columns_written = Columns::Aggregate { robots: vec![3] };
    let folder = robots::run(&dir, "bodies", 5.0, &mixed(), &columns_written);
    let run = RunData::load(&folder).unwrap();
    assert!(run.is_aggregate());
    let robots: Vec<usize> = run.bodies.iter().map(|b| b.robot).collect();
    assert_eq!(robots, [0, 3]);
    let table = columns(&folder);
    assert_column(&run.body(3).unwrap().v_cmd, &table, "r3_v_cmd");
    let svgs = run_svgs(&run).unwrap();
    assert_eq!(
        names(&svgs),
        [
            "trajectories",
            "leader_tracking_errors",
            "leader_velocities",
            "follower_velocities",
            "formation_error_total",
            "position_error_team",
            "estimation_error_team",
            "wheel_speeds",
            "wheel_torques",
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_without_bodies_has_no_body_data() {
    let dir = common::scratch("limits-none");
    let run = RunData::load(&common::run_folder(&dir, "paper-formation", 2.0)).unwrap();
    assert!(run.bodies.is_empty() && run.body(0).is_none());
    assert!(run.summary.limits.is_none() && run.robot_limits(0).is_none());
    assert_eq!(run.wheel_speed_limit(1), None);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shading_intervals_run_from_a_set_row_to_the_next_clear_one() {
    // By hand: 0, 1, 1, 0, 1 at t0…t4 is [t1, t3) and [t4, end).
    let t = [0.0, 0.05, 0.1, 0.15, 0.2];
    let flags = [false, true, true, false, true];
    let expected = [
        Interval {
            start: t[1],
            end: Some(t[3]),
        },
        Interval {
            start: t[4],
            end: None,
        },
    ];
    assert_eq!(set_intervals(t.into_iter().zip(flags)), expected);
    assert_eq!(set_intervals(t.into_iter().zip([false; 5])), []);
    assert_eq!(
        set_intervals(t.into_iter().zip([true; 5])),
        [Interval {
            start: 0.0,
            end: None
        }]
    );

    // The same column written into a run's time series of five rows.
    let dir = common::scratch("limits-intervals");
    let folder = robots::run(&dir, "bodies", 0.2, &mixed(), &Columns::Full);
    let path = folder.join("timeseries.csv");
    let mut reader = csv::Reader::from_path(&path).unwrap();
    let header = reader.headers().unwrap().clone();
    let at = header.iter().position(|h| h == "r1_saturated").unwrap();
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(&header).unwrap();
    let mut times = Vec::new();
    for (record, flag) in reader.records().zip(["0", "1", "1", "0", "1"]) {
        let record = record.unwrap();
        times.push(record[0].parse::<f64>().unwrap());
        let fields: Vec<&str> = record
            .iter()
            .enumerate()
            .map(|(i, f)| if i == at { flag } else { f })
            .collect();
        writer.write_record(fields).unwrap();
    }
    assert_eq!(times.len(), 5);
    std::fs::write(&path, writer.into_inner().unwrap()).unwrap();
    let run = RunData::load(&folder).unwrap();
    let body = run.body(1).unwrap();
    assert_eq!(
        body.saturated,
        [
            Interval {
                start: times[1],
                end: Some(times[3]),
            },
            Interval {
                start: times[4],
                end: None,
            },
        ]
    );
    assert_eq!(body.saturated_rows, 3);
    // Follower 1's shading on its velocity figure: one band per panel, and
    // its strip (the last interval, to the end, has no width).
    let svgs = run_svgs(&run).unwrap();
    let velocities = svg(&svgs, "follower_velocities");
    assert_eq!(rects(velocities, "#1F77B4", "0.12"), 2);
    assert_eq!(rects(velocities, "#1F77B4", "0.75"), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A function of a line of `timeseries.csv` and its number (the header is
/// line 0).
type Edit = Box<dyn Fn(usize, &str) -> String>;

/// `folder`'s time series with `edit` applied to its header and `rows` to
/// its rows, loaded; the error.
fn load_edited(folder: &Path, edit: &Edit, rows: &Edit) -> String {
    let path = folder.join("timeseries.csv");
    let original = std::fs::read_to_string(&path).unwrap();
    let mut edited = String::new();
    for (k, line) in original.lines().enumerate() {
        edited.push_str(&if k == 0 { edit(k, line) } else { rows(k, line) });
        edited.push('\n');
    }
    std::fs::write(&path, edited).unwrap();
    let err = RunData::load(folder).map(|_| ()).unwrap_err().to_string();
    std::fs::write(&path, original).unwrap();
    err
}

#[test]
fn a_malformed_body_block_is_rejected_clearly() {
    let dir = common::scratch("limits-malformed");
    let folder: PathBuf = robots::run(&dir, "bodies", 1.0, &mixed(), &Columns::Full);
    RunData::load(&folder).unwrap();
    // 39 columns of a full run of 3 followers, then the leader's body columns
    // (40–46, wheels and torques), follower 1's (47–51, wheels) and follower
    // 3's (52–58).
    let same = || -> Edit { Box::new(|_, line| line.to_owned()) };
    let columns = "its columns are those of neither a full nor an aggregate run of 3 followers";
    let cases: [(&str, Edit, Edit); 6] = [
        (
            "column 49 is `r1_saturation`, expected `r1_saturated`",
            Box::new(|_, h| h.replace("r1_saturated", "r1_saturation")),
            same(),
        ),
        (
            "column 51 is `r1_wheel_lft`, expected `r1_wheel_left`",
            Box::new(|_, h| h.replace("r1_wheel_left", "r1_wheel_lft")),
            same(),
        ),
        (
            "column 52 is `r4_v_cmd`, but robot 4's own columns are not in the file",
            Box::new(|_, h| h.replace("r3_v_cmd", "r4_v_cmd")),
            same(),
        ),
        (
            "column 47 is `r0_v_cmd`: the robots' body columns must come leader first, then \
             the followers in increasing order",
            Box::new(|_, h| {
                let (before, body) = h.split_at(h.find("r0_v_cmd").unwrap());
                let swapped = body
                    .replace("r0_", "rX_")
                    .replace("r1_", "r0_")
                    .replace("rX_", "r1_");
                format!("{before}{swapped}")
            }),
            same(),
        ),
        (
            "column 59 is `extra` where a robot's body columns should start",
            Box::new(|_, h| format!("{h},extra")),
            Box::new(|_, l| format!("{l},0")),
        ),
        (
            "row 2: r1_saturated is 0.5, not 0 or 1",
            same(),
            Box::new(|k, l| {
                // Row 2 only; r1_saturated is column 49.
                let mut fields: Vec<String> = l.split(',').map(str::to_owned).collect();
                if k == 2 {
                    fields[48] = "0.5".to_owned();
                }
                fields.join(",")
            }),
        ),
    ];
    for (k, (reason, header, rows)) in cases.iter().enumerate() {
        let err = load_edited(&folder, header, rows);
        assert!(err.contains("timeseries.csv"), "case {k}: {err}");
        assert!(err.contains(reason), "case {k}: {err}");
        if k < 5 {
            assert!(
                err.contains(&format!(
                    "{columns}, followed by the robots' body columns: "
                )),
                "case {k}: {err}"
            );
        }
    }
    // A header cut inside a robot's block, rows and all.
    let drop_last: Edit = Box::new(|_, l| l.rsplit_once(',').unwrap().0.to_owned());
    let cut = load_edited(&folder, &drop_last, &drop_last);
    assert!(
        cut.contains("the header ends after column 57, expected `r3_torque_left`"),
        "{cut}"
    );
    // The base columns are checked first, as without bodies.
    let no_e: Edit = Box::new(|_, h| h.replace(",E,", ",F,"));
    let err = load_edited(&folder, &no_e, &same());
    assert!(err.ends_with(columns), "{err}");
    // The file is intact again.
    RunData::load(&folder).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_body_figures_are_drawn_only_for_runs_with_bodies() {
    let dir = common::scratch("limits-figures");
    let run = RunData::load(&robots::run(&dir, "bodies", 30.0, &mixed(), &Columns::Full)).unwrap();
    let out = dir.join("figures");
    let files = draw_run(&run, &out, &[Format::Png, Format::Svg]).unwrap();
    let stems: Vec<&str> = PAPER
        .iter()
        .copied()
        .chain(["wheel_speeds", "wheel_torques"])
        .collect();
    let wanted: Vec<PathBuf> = stems
        .iter()
        .flat_map(|s| ["png", "svg"].map(|e| out.join(format!("{s}.{e}"))))
        .collect();
    assert_eq!(files, wanted);
    for file in &files {
        assert!(
            std::fs::metadata(file).unwrap().len() > 1000,
            "{}",
            file.display()
        );
    }
    for stem in ["wheel_speeds", "wheel_torques"] {
        let png = png::Decoder::new(std::fs::File::open(out.join(format!("{stem}.png"))).unwrap());
        let info = png.read_info().unwrap().info().clone();
        assert_eq!((info.width, info.height), (1200, 1000), "{stem}");
    }
    let svgs = run_svgs(&run).unwrap();
    assert_eq!(names(&svgs), stems);
    // The wheel speeds against their limit, the robots' from summary.json.
    let wheels = texts(svg(&svgs, "wheel_speeds"));
    for text in [
        "leader",
        "r1",
        "r3",
        "±max wheel speed (6.67 rad/s)",
        "Right wheel speed",
    ] {
        assert!(wheels.iter().any(|t| t == text), "{text} not in {wheels:?}");
    }
    assert!(!wheels.iter().any(|t| t == "r2"), "{wheels:?}");
    // The torques are far below their limit of 1.4 N·m: it is only named.
    let torques = texts(svg(&svgs, "wheel_torques"));
    assert!(
        torques
            .iter()
            .any(|t| t == "±max torque (1.4 N·m, off the axis)"),
        "{torques:?}"
    );
    assert!(!torques.iter().any(|t| t == "r1"), "{torques:?}");
    // Commands dashed and limits shaded on the velocity figures.
    let followers = texts(svg(&svgs, "follower_velocities"));
    for text in ["controller command", "limit acting"] {
        assert!(followers.iter().any(|t| t == text), "{followers:?}");
    }
    let leader = texts(svg(&svgs, "leader_velocities"));
    assert!(leader.iter().any(|t| t == "v₀ command"), "{leader:?}");
    assert!(rects(svg(&svgs, "follower_velocities"), "#1F77B4", "0.12") > 0);

    // Without bodies: none of this.
    let plain = RunData::load(&common::run_folder(&dir, "paper-formation", 5.0)).unwrap();
    assert!(plain.bodies.is_empty() && plain.summary.limits.is_none());
    let svgs = run_svgs(&plain).unwrap();
    assert_eq!(names(&svgs), PAPER);
    for f in &svgs {
        let t = texts(&f.svg);
        assert!(
            !t.iter()
                .any(|t| t.contains("command") || t.contains("limit")),
            "{}: {t:?}",
            f.name
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bodies_without_wheels_or_dynamics_draw_only_what_they_have() {
    let dir = common::scratch("limits-partial");
    // Caps only: shading and commands, no wheel figure.
    let capped = Body {
        max_speed: Some(0.2),
        max_turn_rate: Some(1.0),
        ..Body::UNICYCLE
    };
    let bodies = vec![Body::UNICYCLE, capped, capped, capped];
    let run = RunData::load(&robots::run(&dir, "capped", 5.0, &bodies, &Columns::Full)).unwrap();
    assert!(
        run.bodies
            .iter()
            .all(|b| b.wheels.is_none() && b.torques.is_none())
    );
    let svgs = run_svgs(&run).unwrap();
    assert_eq!(names(&svgs), PAPER);
    assert!(texts(svg(&svgs, "follower_velocities")).contains(&"controller command".to_owned()));
    // The leader is ideal: its figure has no command.
    assert!(!texts(svg(&svgs, "leader_velocities")).contains(&"v₀ command".to_owned()));
    // Wheels without dynamics: wheel speeds, no torques.
    let wheeled = vec![robots::turtlebot(false); 4];
    let run = RunData::load(&robots::run(&dir, "wheels", 5.0, &wheeled, &Columns::Full)).unwrap();
    let svgs = run_svgs(&run).unwrap();
    assert_eq!(names(&svgs).last(), Some(&"wheel_speeds"));
    assert_eq!(svgs.len(), PAPER.len() + 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The cells' texts of each row of the table `id` of `html`, tags dropped.
fn table_rows(html: &str, id: &str) -> Vec<Vec<String>> {
    let open = format!("id=\"{id}\"");
    let start = html.find(&open).unwrap_or_else(|| panic!("no table {id}"));
    let end = start + html[start..].find("</table>").unwrap();
    let table = &html[start..end];
    let text = |cell: &str| -> String {
        let mut out = String::new();
        let mut tag = false;
        for c in cell.chars() {
            match c {
                '<' => tag = true,
                '>' => tag = false,
                c if !tag => out.push(c),
                _ => {}
            }
        }
        out.replace("&amp;", "&").trim().to_owned()
    };
    table
        .split("<tr>")
        .skip(1)
        .map(|row| {
            let mut rest = row.split("</tr>").next().unwrap();
            let mut cells = Vec::new();
            while let Some(i) = rest.find("<t") {
                let close = format!("</t{}>", &rest[i + 2..i + 3]);
                let end = i + rest[i..].find(&close).unwrap();
                cells.push(text(&rest[i..end]));
                rest = &rest[end + close.len()..];
            }
            cells
        })
        .collect()
}

/// The caption of the table `id` of `html`.
fn caption(html: &str, id: &str) -> String {
    let start = html.find(&format!("id=\"{id}\"")).unwrap();
    let from = start + html[start..].find("<caption>").unwrap() + "<caption>".len();
    let to = from + html[from..].find("</caption>").unwrap();
    html[from..to].to_owned()
}

fn robot(
    name: &str,
    fraction: f64,
    wheels: Option<(f64, f64)>,
    torque: Option<(f64, f64)>,
) -> RobotLimits {
    RobotLimits {
        robot: name.to_owned(),
        saturated_fraction: fraction,
        max_wheel_speed: wheels.map(|w| w.0),
        wheel_speed_limit: wheels.map(|w| w.1),
        max_torque: torque.map(|t| t.0),
        torque_limit: torque.map(|t| t.1),
        max_speed: 0.2,
        max_turn_rate: 1.0,
    }
}

#[test]
fn the_report_shows_the_limits_table() {
    let dir = common::scratch("limits-report");
    let mut run =
        RunData::load(&robots::run(&dir, "bodies", 2.0, &mixed(), &Columns::Full)).unwrap();
    let html = run_report(&run, &[]);
    assert_eq!(
        table_rows(&html, "metrics-limits").len(),
        4,
        "a header and 3 robots"
    );

    // Hand-made limits, hand-checked cells.
    run.summary.limits = Some(LimitsSummary {
        robots_with_limits: 3,
        robots_saturated: 2,
        max_saturated_fraction: 0.125,
        max_wheel_speed: 6.67,
        max_torque: 0.5,
        per_robot: Some(vec![
            robot("leader", 0.125, Some((6.2, 6.67)), Some((0.5, 1.4))),
            robot("follower 1", 0.0, Some((3.5, 6.67)), None),
            robot("follower 3", 0.0421875, None, None),
        ]),
    });
    let html = run_report(&run, &[]);
    assert_eq!(
        caption(&html, "metrics-limits"),
        "Limits (a limit acted on 2 of the 3 robots with limits)"
    );
    assert_eq!(
        table_rows(&html, "metrics-limits"),
        [
            vec![
                "robot",
                "limit acting% of the steps",
                "largest wheel speed / limitrad/s",
                "largest torque / limitN·m"
            ],
            vec!["leader", "12.5 %", "6.2 / 6.67", "0.5 / 1.4"],
            vec!["follower 1", "0 %", "3.5 / 6.67", "–"],
            vec!["follower 3", "4.219 %", "–", "–"],
        ]
    );
    // The leader's swatch is its colour.
    assert!(html.contains("<tr><th scope=\"row\"><span class=\"swatch\" style=\"background:#d62728\"></span>leader</th>"));

    // A team too large to list: the largest of each.
    if let Some(l) = run.summary.limits.as_mut() {
        l.per_robot = None;
        l.robots_with_limits = 61;
    }
    let html = run_report(&run, &[]);
    assert_eq!(
        table_rows(&html, "metrics-limits")[1],
        ["largest of the 61 robots", "12.5 %", "6.67", "0.5"]
    );

    // Without limits, no table.
    run.summary.limits = None;
    assert!(!run_report(&run, &[]).contains("metrics-limits"));
    std::fs::remove_dir_all(&dir).unwrap();
}
