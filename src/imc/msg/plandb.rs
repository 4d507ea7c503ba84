//! The on-board plan database protocol.

use crate::imc::message::Message;
use crate::imc::plaintext::Plaintext;

imc_enum! {
    /// `PlanDB.type`.
    PlanDBType: u8 { REQUEST = 0, SUCCESS = 1, FAILURE = 2, IN_PROGRESS = 3 }
}

imc_enum! {
    /// `PlanDB.op`.
    PlanDBOp: u8 {
        SET = 0,
        DEL = 1,
        GET = 2,
        GET_INFO = 3,
        CLEAR = 4,
        GET_STATE = 5,
        GET_DSTATE = 6,
        BOOT = 7,
    }
}

imc_message! {
    /// Plan database request or reply.
    PlanDB = 556 {
        /// Request or reply kind.
        r#type: PlanDBType => "Enumerated",
        /// Operation.
        op: PlanDBOp => "Enumerated",
        /// Request id.
        request_id: u16,
        /// Plan id.
        plan_id: Plaintext,
        /// Argument (PlanSpecification, PlanDBInformation, PlanDBState or null).
        arg: Option<Box<Message>>,
        /// Information text.
        info: Plaintext,
    }
}

imc_message! {
    /// State of the plan database.
    PlanDBState = 557 {
        /// Number of plans.
        plan_count: u16,
        /// Size of all plans.
        plan_size: u32,
        /// Time of the last change, epoch.
        change_time: f64 => "s",
        /// System that made the last change.
        change_sid: u16,
        /// Name of that system.
        change_sname: Plaintext,
        /// MD5 of the database.
        md5: Vec<u8>,
        /// Per-plan information.
        plans_info: Vec<PlanDBInformation>,
    }
}

imc_message! {
    /// Information about one stored plan.
    PlanDBInformation = 558 {
        /// Plan id.
        plan_id: Plaintext,
        /// Plan size.
        plan_size: u16,
        /// Time of the last change, epoch.
        change_time: f64,
        /// System that made the last change.
        change_sid: u16,
        /// Name of that system.
        change_sname: Plaintext,
        /// MD5 of the plan.
        md5: Vec<u8>,
    }
}
