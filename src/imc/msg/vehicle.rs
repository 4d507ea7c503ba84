//! Vehicle supervisor messages.

use crate::imc::enums::CLoopsMask;
use crate::imc::message::Message;
use crate::imc::plaintext::Plaintext;

imc_enum! {
    /// `VehicleState.op_mode`.
    VehicleStateOpMode: u8 {
        SERVICE = 0,
        CALIBRATION = 1,
        ERROR = 2,
        MANEUVER = 3,
        EXTERNAL = 4,
        BOOT = 5,
    }
}

imc_bitfield! {
    /// `VehicleState.flags`.
    VehicleStateFlags: u8 { MANEUVER_DONE = 0x01 }
}

imc_message! {
    /// Operating mode and maneuver status of the vehicle.
    VehicleState = 500 {
        /// Operating mode.
        op_mode: VehicleStateOpMode => "Enumerated",
        /// Number of entities in error.
        error_count: u8,
        /// Comma-separated labels of entities in error.
        error_ents: Plaintext,
        /// IMC id of the running maneuver (0xFFFF none).
        maneuver_type: u16,
        /// Start time of the maneuver, epoch (-1 none).
        maneuver_stime: f64 => "s",
        /// Maneuver ETA (65535 unknown).
        maneuver_eta: u16 => "s",
        /// Enabled control loops.
        control_loops: CLoopsMask => "Bitfield",
        /// Flags.
        flags: VehicleStateFlags => "Bitfield",
        /// Last error text.
        last_error: Plaintext,
        /// Time of the last error, epoch.
        last_error_time: f64 => "s",
    }
}

imc_enum! {
    /// `VehicleCommand.type`.
    VehicleCommandType: u8 { REQUEST = 0, SUCCESS = 1, IN_PROGRESS = 2, FAILURE = 3 }
}

imc_enum! {
    /// `VehicleCommand.command`.
    VehicleCommandCommand: u8 {
        EXEC_MANEUVER = 0,
        STOP_MANEUVER = 1,
        START_CALIBRATION = 2,
        STOP_CALIBRATION = 3,
    }
}

imc_message! {
    /// Command to the vehicle supervisor (used by DUNE's plan engine).
    VehicleCommand = 501 {
        /// Request or reply.
        r#type: VehicleCommandType => "Enumerated",
        /// Request id.
        request_id: u16,
        /// Command.
        command: VehicleCommandCommand => "Enumerated",
        /// Maneuver to execute (or null).
        maneuver: Option<Box<Message>>,
        /// Calibration time.
        calib_time: u16 => "s",
        /// Information text.
        info: Plaintext,
    }
}

imc_message! {
    /// Abort everything (acted on only when addressed to the vehicle).
    Abort = 550 {}
}
