//! Plan messages: specification, control, state, statistics, generation.

use crate::imc::message::Message;
use crate::imc::plaintext::Plaintext;

imc_message! {
    /// A plan: maneuvers, transitions, variables and actions.
    PlanSpecification = 551 {
        /// Plan id.
        plan_id: Plaintext,
        /// Description.
        description: Plaintext,
        /// Variable namespace.
        vnamespace: Plaintext,
        /// Plan variables.
        variables: Vec<PlanVariable>,
        /// Id of the first maneuver.
        start_man_id: Plaintext,
        /// Maneuvers.
        maneuvers: Vec<PlanManeuver>,
        /// Transitions between maneuvers.
        transitions: Vec<PlanTransition>,
        /// Actions at plan start.
        start_actions: Vec<Message>,
        /// Actions at plan end.
        end_actions: Vec<Message>,
    }
}

imc_message! {
    /// One maneuver of a plan.
    PlanManeuver = 552 {
        /// Maneuver id within the plan.
        maneuver_id: Plaintext,
        /// The maneuver message (Goto, Loiter, ...).
        data: Option<Box<Message>>,
        /// Actions at maneuver start.
        start_actions: Vec<Message>,
        /// Actions at maneuver end.
        end_actions: Vec<Message>,
    }
}

imc_message! {
    /// A transition between two maneuvers of a plan.
    PlanTransition = 553 {
        /// Source maneuver id.
        source_man: Plaintext,
        /// Destination maneuver id (`_done_`, `_error_` end the plan).
        dest_man: Plaintext,
        /// Condition text (ignored by DUNE).
        conditions: Plaintext,
        /// Actions on transition.
        actions: Vec<Message>,
    }
}

imc_enum! {
    /// `PlanControl.type`.
    PlanControlType: u8 { REQUEST = 0, SUCCESS = 1, FAILURE = 2, IN_PROGRESS = 3 }
}

imc_enum! {
    /// `PlanControl.op`.
    PlanControlOp: u8 { START = 0, STOP = 1, LOAD = 2, GET = 3 }
}

imc_bitfield! {
    /// `PlanControl.flags`.
    PlanControlFlags: u16 { CALIBRATE = 0x0001, IGNORE_ERRORS = 0x0002 }
}

imc_message! {
    /// Plan control request or reply.
    PlanControl = 559 {
        /// Request or reply kind.
        r#type: PlanControlType => "Enumerated",
        /// Operation.
        op: PlanControlOp => "Enumerated",
        /// Request id (echoed in replies).
        request_id: u16,
        /// Plan id.
        plan_id: Plaintext,
        /// Flags.
        flags: PlanControlFlags => "Bitfield",
        /// Argument: PlanSpecification, a maneuver, PlanStatistics or null.
        arg: Option<Box<Message>>,
        /// Human-readable information (replies).
        info: Plaintext,
    }
}

imc_enum! {
    /// `PlanControlState.state`.
    PlanControlStateState: u8 { BLOCKED = 0, READY = 1, INITIALIZING = 2, EXECUTING = 3 }
}

imc_enum! {
    /// `PlanControlState.last_outcome`.
    PlanControlStateLastOutcome: u8 { NONE = 0, SUCCESS = 1, FAILURE = 2 }
}

imc_message! {
    /// State of the plan engine.
    PlanControlState = 560 {
        /// Engine state.
        state: PlanControlStateState => "Enumerated",
        /// Loaded / running plan id.
        plan_id: Plaintext,
        /// Plan ETA (-1 unknown).
        plan_eta: i32 => "s",
        /// Plan progress (negative unknown).
        plan_progress: f32 => "%",
        /// Current maneuver id.
        man_id: Plaintext,
        /// IMC id of the current maneuver (0xFFFF none).
        man_type: u16,
        /// Maneuver ETA (65535 unknown in practice).
        man_eta: i32 => "s",
        /// Outcome of the last plan.
        last_outcome: PlanControlStateLastOutcome => "Enumerated",
    }
}

imc_enum! {
    /// `PlanVariable.type`.
    PlanVariableType: u8 { BOOLEAN = 0, NUMBER = 1, TEXT = 2, MESSAGE = 3 }
}

imc_enum! {
    /// `PlanVariable.access`.
    PlanVariableAccess: u8 { INPUT = 0, OUTPUT = 1, LOCAL = 2 }
}

imc_message! {
    /// A plan variable.
    PlanVariable = 561 {
        /// Name.
        name: Plaintext,
        /// Value.
        value: Plaintext,
        /// Type.
        r#type: PlanVariableType => "Enumerated",
        /// Access.
        access: PlanVariableAccess => "Enumerated",
    }
}

imc_enum! {
    /// `PlanGeneration.cmd`.
    PlanGenerationCmd: u8 { GENERATE = 0, EXECUTE = 1 }
}

imc_enum! {
    /// `PlanGeneration.op`.
    PlanGenerationOp: u8 { REQUEST = 0, ERROR = 1, SUCCESS = 2 }
}

imc_message! {
    /// Request to generate (and execute) a plan from a template.
    PlanGeneration = 562 {
        /// Command.
        cmd: PlanGenerationCmd => "Enumerated",
        /// Operation.
        op: PlanGenerationOp => "Enumerated",
        /// Plan id.
        plan_id: Plaintext,
        /// `key=value;...` parameters.
        params: Plaintext => "TupleList",
    }
}

imc_enum! {
    /// `PlanStatistics.type`.
    PlanStatisticsType: u8 { PREPLAN = 0, INPLAN = 1, POSTPLAN = 2 }
}

imc_bitfield! {
    /// `PlanStatistics.properties`.
    PlanStatisticsProperties: u8 {
        BASIC = 0x00,
        NONLINEAR = 0x01,
        INFINITE = 0x02,
        CYCLICAL = 0x04,
        ALL = 0x07,
    }
}

imc_message! {
    /// Statistics of a plan (durations, distances, actions, fuel).
    PlanStatistics = 564 {
        /// Plan id.
        plan_id: Plaintext,
        /// When the statistics were computed.
        r#type: PlanStatisticsType => "Enumerated",
        /// Plan properties.
        properties: PlanStatisticsProperties => "Bitfield",
        /// Durations.
        durations: Plaintext => "TupleList",
        /// Distances.
        distances: Plaintext => "TupleList",
        /// Actions.
        actions: Plaintext => "TupleList",
        /// Fuel.
        fuel: Plaintext => "TupleList",
    }
}
