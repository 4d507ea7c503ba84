//! Entity messages: state, information, lists and activation.

use crate::imc::plaintext::Plaintext;

imc_enum! {
    /// `EntityState.state`.
    EntityStateState: u8 { BOOT = 0, NORMAL = 1, FAULT = 2, ERROR = 3, FAILURE = 4 }
}

imc_bitfield! {
    /// `EntityState.flags`.
    EntityStateFlags: u8 { HUMAN_INTERVENTION = 0x01 }
}

imc_message! {
    /// State of an entity (task) of a system, reported periodically.
    EntityState = 1 {
        /// Health state.
        state: EntityStateState => "Enumerated",
        /// Flags.
        flags: EntityStateFlags => "Bitfield",
        /// Human-readable description.
        description: Plaintext,
    }
}

imc_message! {
    /// Information about an entity (label, component, activation times).
    EntityInfo = 3 {
        /// Entity id.
        id: u8,
        /// Entity label.
        label: Plaintext,
        /// Task (component) name.
        component: Plaintext,
        /// Activation time.
        act_time: u16 => "s",
        /// Deactivation time.
        deact_time: u16 => "s",
    }
}

imc_message! {
    /// Request for the EntityInfo of entity `id`.
    QueryEntityInfo = 4 {
        /// Entity id.
        id: u8,
    }
}

imc_enum! {
    /// `EntityList.op`.
    EntityListOp: u8 { REPORT = 0, QUERY = 1, RELOAD = 2 }
}

imc_message! {
    /// Entity list query / report (`label=id;...`).
    EntityList = 5 {
        /// Operation.
        op: EntityListOp => "Enumerated",
        /// `Label=id` tuple list.
        list: Plaintext => "TupleList",
    }
}

imc_enum! {
    /// `EntityActivationState.state`.
    EntityActivationStateState: u8 {
        INACTIVE = 0,
        ACTIVE = 1,
        ACT_IP = 2,
        ACT_DONE = 3,
        ACT_FAIL = 4,
        DEACT_IP = 5,
        DEACT_DONE = 6,
        DEACT_FAIL = 7,
    }
}

imc_message! {
    /// Activation state of an entity.
    EntityActivationState = 14 {
        /// Activation state.
        state: EntityActivationStateState => "Enumerated",
        /// Error text.
        error: Plaintext,
    }
}
