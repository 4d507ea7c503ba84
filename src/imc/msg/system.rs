//! System-level messages: heartbeat, announce, services, log book.

use crate::imc::enums::SystemType;
use crate::imc::plaintext::Plaintext;

imc_enum! {
    /// `LogBookEntry.type`.
    LogBookEntryType: u8 { INFO = 0, WARNING = 1, ERROR = 2, CRITICAL = 3, DEBUG = 4 }
}

imc_message! {
    /// One log line of a system (DUNE emits one per console message).
    LogBookEntry = 103 {
        /// Severity.
        r#type: LogBookEntryType => "Enumerated",
        /// Time of the entry, epoch seconds.
        htime: f64 => "s",
        /// Context (DUNE task name).
        context: Plaintext,
        /// Text.
        text: Plaintext,
    }
}

imc_message! {
    /// Liveness beacon (empty payload).
    Heartbeat = 150 {}
}

imc_message! {
    /// System announcement (name, type, position, service URIs).
    Announce = 151 {
        /// System name.
        sys_name: Plaintext,
        /// System type.
        sys_type: SystemType => "Enumerated",
        /// Controlling system (0xFFFF none).
        owner: u16,
        /// Latitude WGS-84 (0 = unknown).
        lat: f64 => "rad",
        /// Longitude WGS-84 (0 = unknown).
        lon: f64 => "rad",
        /// Height above the WGS-84 ellipsoid.
        height: f32 => "m",
        /// `;`-separated service URIs.
        services: Plaintext,
    }
}

imc_bitfield! {
    /// `AnnounceService.service_type`.
    AnnounceServiceServiceType: u8 { EXTERNAL = 0x01, LOCAL = 0x02 }
}

imc_message! {
    /// Announcement of one service URI.
    AnnounceService = 152 {
        /// Service URI.
        service: Plaintext,
        /// Visibility.
        service_type: AnnounceServiceServiceType => "Bitfield",
    }
}
