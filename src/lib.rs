//! `imc_ros2`: LSTS IMC vehicles (LAUV/DUNE) in a ROS 2 graph.
//!
//! Three programs carry the product: `imc_bridge` (IMC <-> ROS, one node per
//! vehicle), `formation_coordinator` (the formation method behind ROS topics and
//! services) and `lauv_sim` (a LAUV that talks IMC like DUNE's simulator). The
//! layers, the data path and who owns which state are in `docs/architecture.md`;
//! the method in `docs/formation-method.md`; the wire facts in
//! `docs/imc-protocol.md`; topics, services and QoS in `docs/ros-interface.md`.
//!
//! # Layers
//!
//! * [`imc`]: the IMC protocol (packets, typed messages, sans-IO codec, logs).
//! * [`geo`]: WGS-84 geodesy and local frames.
//! * [`link`]: IMC transports (TCP, UDP) with reconnect and link state.
//! * [`formation`]: the cooperative formation method, pure logic.
//! * [`sim`]: `lauv_sim`, a LAUV that behaves like DUNE's simulator.
//! * [`ros`]: ROS 2 message structs, QoS, participant setup and the nodes.
//! * [`bag`]: rosbag2 (MCAP) bags: writer, reader, schemas, CDR codec.
//! * [`plot`]: figures of a run (SVG/PNG) from a bag or a summary.
//! * [`relay`]: a seeded link-impairment relay (delay, loss, cuts, ...) for rehearsing bad links.
//! * [`console`]: `formation_console`'s state, rules, JSON API and web server.
//! * [`cli`], [`clock`], [`config_error`]: flags and logging every executable
//!   shares, time (the cores' one [`clock::Time`], the monotonic clock the IO edges
//!   read, the one wall-clock read), the one configuration error type.
//!
//! The test rig (formation scenario harness and comparison report, soak support,
//! fuzz entry points) is the separate crate `imc_ros2_dev` (`crates/imc_ros2_dev`),
//! used only by tests, benches, examples and `fuzz/`.
//!
//! # Where does behaviour X live?
//!
//! | if you want to know ... | look at |
//! |---|---|
//! | how bytes become IMC packets (sync, CRC, byte order, garbage skipping) | [`imc::StreamDecoder`], [`imc::Packet`], [`imc::crc`] |
//! | the fields of an IMC message, enums and bitfields | [`imc::msg`], [`imc::enums`]; run-time `IMC.xml`: [`imc::xml`] |
//! | IMC as JSON (`imc_tool`), DUNE's `.lsf` logs | [`imc::json`], [`imc::lsf`] |
//! | how a link connects, reconnects, detects silence | [`link::LinkHandle`], [`link::backoff`], [`link::liveness`] |
//! | request ids, resends and deadlines of a PlanControl | [`link::tracker`], [`link::conversation`] |
//! | how the vehicle's IMC address and name are learnt; UDP announce | [`link::identity`], [`link::udp`] |
//! | which ROS topics a packet becomes (NavSatFix, Odometry, ...) | [`ros::bridge::translate`], per message [`ros::imc_mirror`] |
//! | why the bridge refuses a request | [`ros::bridge::validate`], geofence [`ros::bridge::fence`], stale replays [`ros::bridge::freshness`] |
//! | who gets a reply; the in-flight limit | [`ros::bridge::requests`] |
//! | when the bridge parks a vehicle (coordinator silent) | [`ros::bridge::watchdog`] |
//! | the bridge's audit trail, its YAML file | [`ros::bridge::audit`], [`ros::bridge::config`] |
//! | QoS of each topic; DDS domain and loopback; DDS Security | [`ros::qos`], [`ros::participant`], [`ros::security`] |
//! | the mission file and its checks | [`formation::mission`], [`formation::validate`] |
//! | slave paths, lead-in points, path collision check | [`formation::plan`] |
//! | phases, TC1/TC2, CS1-CS5, faults, speed sync | [`formation::Controller`] (`src/formation/controller/`: `tc1.rs`, `tc2.rs`, `supervise.rs`, ...) |
//! | the PlanControl requests the method sends | [`formation::request`] |
//! | coordinator: mission loading, request follow-up, team changes | [`ros::coordinator::core`] |
//! | coordinator: status/request messages; the operator's event texts | [`ros::coordinator::formation_msgs`], [`ros::coordinator::mission_log`] |
//! | coordinator: the headless summary, autostart, envelope checks | [`ros::coordinator::journal`], [`ros::coordinator::autostart`], [`ros::coordinator::envelope`] |
//! | how the simulated LAUV moves; its profiles (ideal, DUNE, realistic) | [`sim::model`], [`sim::profile`] |
//! | how the simulator runs a plan like DUNE (PlanControl, PlanDB) | [`sim::engine`], [`sim::plan`], [`sim::plandb`] |
//! | simulator faults; its TCP/UDP servers; its team file | [`sim::faults`], [`sim::server`], [`sim::config`] |
//! | recording and reading bags | [`bag::record`], [`bag::writer`], [`bag::reader`] |
//! | figures of a run | [`plot::figures`], [`plot::from_bag`] |
//! | link impairments (delay, loss, cuts) | [`relay::impairment`], [`relay::driver`] |
//! | the console's actions and who may do them | [`console::actions`], [`console::auth`] |
//! | the terminal team view | [`ros::view`] |
//! | what time a core is handed, and from which clock | [`clock`] (policy in its module docs) |
//! | the command line of each executable | `src/bin/` (shared flags: [`cli`]) |

pub mod bag;
pub mod cli;
pub mod clock;
pub mod config_error;
pub mod console;
pub mod formation;
pub mod geo;
pub mod imc;
pub mod link;
pub mod plot;
pub mod relay;
pub mod ros;
pub mod sim;
