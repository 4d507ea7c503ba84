//! Who the vehicle is: its IMC address and system name, configured or learned (pure).
//!
//! A link can also carry other systems' packets (DUNE relays Announces of its neighbours,
//! and over UDP it relays everything on its bus), so learning is cautious:
//!
//! 1. A configured address is never replaced; a configured name is never replaced.
//! 2. Without a configured address, an Announce whose `sys_name` equals the configured name
//!    gives the address; until then the first EstimatedState's `src` gives it (a vehicle
//!    publishes its own navigation state); failing both, the first Announce from a non-CCU
//!    system gives a *tentative* address that a later EstimatedState from another address
//!    replaces.
//! 3. The name is learned from an Announce whose `src` is the vehicle address.
//! 4. Mismatches (a configured name announced under another address, the vehicle address
//!    announcing another name, EstimatedState only from another address than the
//!    configured one) are reported in [`Identity::mismatch`]; the configuration wins.

/// Something that arrived and tells us about identities.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observation<'a> {
    /// An Announce from `src`.
    Announce {
        /// Header `src`.
        src: u16,
        /// Announce `sys_name`.
        sys_name: &'a str,
        /// Announce `sys_type` is CCU (an operator console, not a vehicle).
        is_ccu: bool,
    },
    /// An EstimatedState from `src`.
    EstimatedState {
        /// Header `src`.
        src: u16,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    Configured,
    AnnouncedName,
    EstimatedState,
    Tentative,
}

/// The vehicle's identity as configured and as learned (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct Identity {
    configured_name: Option<String>,
    id: Option<(u16, Source)>,
    name: Option<String>,
    state_from_vehicle: bool,
    mismatch: Option<String>,
}

impl Identity {
    /// Start from the configured address and name (either may be unknown).
    pub fn new(vehicle_imc_id: Option<u16>, vehicle_name: Option<String>) -> Self {
        Identity {
            id: vehicle_imc_id.map(|id| (id, Source::Configured)),
            name: vehicle_name.clone(),
            configured_name: vehicle_name,
            state_from_vehicle: false,
            mismatch: None,
        }
    }

    /// The vehicle's IMC address, if known.
    pub fn vehicle_id(&self) -> Option<u16> {
        self.id.map(|(id, _)| id)
    }

    /// The vehicle's system name, if known.
    pub fn vehicle_name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The last mismatch between configuration and what arrived, if any.
    pub fn mismatch(&self) -> Option<&str> {
        self.mismatch.as_deref()
    }

    /// Learn from `obs`. Returns true if address, name or mismatch changed.
    pub fn observe(&mut self, obs: Observation<'_>) -> bool {
        let before = (self.id, self.name.clone(), self.mismatch.clone());
        match obs {
            Observation::Announce {
                src,
                sys_name,
                is_ccu,
            } => self.on_announce(src, sys_name, is_ccu),
            Observation::EstimatedState { src } => self.on_estimated_state(src),
        }
        before != (self.id, self.name.clone(), self.mismatch.clone())
    }

    fn on_announce(&mut self, src: u16, sys_name: &str, is_ccu: bool) {
        let configured_name = self.configured_name.as_deref();
        match self.id {
            Some((id, _)) if id == src => match configured_name {
                Some(want) if want != sys_name => {
                    self.mismatch = Some(format!(
                        "vehicle 0x{src:04X} announces itself as `{sys_name}`, configured name is `{want}`"
                    ));
                }
                Some(_) => {}
                None => self.name = Some(sys_name.to_owned()),
            },
            Some((id, Source::Configured)) if configured_name == Some(sys_name) => {
                self.mismatch = Some(format!(
                    "`{sys_name}` announces address 0x{src:04X}, configured address is 0x{id:04X}"
                ));
            }
            Some((_, Source::Configured)) => {}
            Some((_, Source::AnnouncedName)) => {}
            _ if configured_name == Some(sys_name) => {
                self.id = Some((src, Source::AnnouncedName));
            }
            None if configured_name.is_none() && !is_ccu => {
                self.id = Some((src, Source::Tentative));
                self.name = Some(sys_name.to_owned());
            }
            _ => {}
        }
    }

    fn on_estimated_state(&mut self, src: u16) {
        match self.id {
            Some((id, Source::Configured)) => {
                if id == src {
                    self.state_from_vehicle = true;
                    return;
                }
                if !self.state_from_vehicle {
                    self.mismatch = Some(format!(
                        "EstimatedState comes from 0x{src:04X}, configured vehicle address is 0x{id:04X}"
                    ));
                }
            }
            Some((_, Source::AnnouncedName | Source::EstimatedState)) => {}
            Some((id, Source::Tentative)) if id == src => {
                self.id = Some((src, Source::EstimatedState));
            }
            Some((_, Source::Tentative)) | None => {
                self.id = Some((src, Source::EstimatedState));
                if self.configured_name.is_none() {
                    // The tentative name belonged to the tentative address.
                    self.name = None;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn announce(src: u16, sys_name: &str) -> Observation<'_> {
        Observation::Announce {
            src,
            sys_name,
            is_ccu: false,
        }
    }

    #[test]
    fn learns_address_from_estimated_state_and_name_from_announce() {
        let mut i = Identity::new(None, None);
        assert!(i.observe(Observation::EstimatedState { src: 0xD1 }));
        assert_eq!(i.vehicle_id(), Some(0xD1));
        assert_eq!(i.vehicle_name(), None);
        // A neighbour's relayed Announce does not change anything.
        assert!(!i.observe(announce(0xD2, "lauv-simulator-2")));
        assert!(i.observe(announce(0xD1, "lauv-simulator-1")));
        assert_eq!(i.vehicle_name(), Some("lauv-simulator-1"));
        // Another system's EstimatedState does not steal the address.
        assert!(!i.observe(Observation::EstimatedState { src: 0xD2 }));
        assert_eq!(i.vehicle_id(), Some(0xD1));
        assert_eq!(i.mismatch(), None);
    }

    #[test]
    fn tentative_announce_replaced_by_estimated_state() {
        let mut i = Identity::new(None, None);
        // A console's Announce is never taken for the vehicle.
        i.observe(Observation::Announce {
            src: 0x4000,
            sys_name: "neptus",
            is_ccu: true,
        });
        assert_eq!(i.vehicle_id(), None);
        i.observe(announce(0xD2, "lauv-simulator-2"));
        assert_eq!(i.vehicle_id(), Some(0xD2));
        assert_eq!(i.vehicle_name(), Some("lauv-simulator-2"));
        i.observe(Observation::EstimatedState { src: 0xD1 });
        assert_eq!(i.vehicle_id(), Some(0xD1));
        assert_eq!(i.vehicle_name(), None);
    }

    #[test]
    fn configured_name_finds_its_address() {
        let mut i = Identity::new(None, Some("lauv-xplore-1".into()));
        i.observe(announce(0xD1, "lauv-simulator-1"));
        assert_eq!(i.vehicle_id(), None);
        i.observe(announce(0x1F, "lauv-xplore-1"));
        assert_eq!(i.vehicle_id(), Some(0x1F));
        i.observe(Observation::EstimatedState { src: 0xD1 });
        assert_eq!(i.vehicle_id(), Some(0x1F));
        assert_eq!(i.vehicle_name(), Some("lauv-xplore-1"));
    }

    #[test]
    fn configured_address_mismatches_are_reported() {
        let mut i = Identity::new(Some(0xD1), Some("lauv-simulator-1".into()));
        assert!(i.observe(announce(0xD1, "lauv-simulator-9")));
        assert!(i.mismatch().unwrap().contains("lauv-simulator-9"));
        assert_eq!(i.vehicle_name(), Some("lauv-simulator-1"));
        let mut j = Identity::new(Some(0xD1), Some("lauv-simulator-1".into()));
        j.observe(announce(0xD5, "lauv-simulator-1"));
        assert!(j.mismatch().unwrap().contains("0x00D5"));
        assert_eq!(j.vehicle_id(), Some(0xD1));
    }

    #[test]
    fn estimated_state_from_wrong_address_is_a_mismatch_unless_vehicle_seen() {
        let mut i = Identity::new(Some(0xD1), None);
        i.observe(Observation::EstimatedState { src: 0xD7 });
        assert!(i.mismatch().unwrap().contains("0x00D7"));
        assert_eq!(i.vehicle_id(), Some(0xD1));
        let mut j = Identity::new(Some(0xD1), None);
        j.observe(Observation::EstimatedState { src: 0xD1 });
        j.observe(Observation::EstimatedState { src: 0xD7 });
        assert_eq!(j.mismatch(), None);
        j.observe(announce(0xD1, "lauv-simulator-1"));
        assert_eq!(j.vehicle_name(), Some("lauv-simulator-1"));
    }
}
