//! The on-board plan store (DUNE's Plan.DB task), in memory.
//!
//! Answers every PlanDB REQUEST (DUNE does not check `dst`): SET, DEL, GET,
//! GET_INFO, CLEAR, GET_STATE (summary), GET_DSTATE (with the per-plan list).
//! Each plan's MD5 is computed over its encoded PlanSpecification payload; the
//! database MD5 over the plans' MD5s in plan id order.

use std::collections::BTreeMap;

use crate::imc::{
    Message, Plaintext, PlanDB, PlanDBInformation, PlanDBOp, PlanDBState, PlanDBType,
    PlanSpecification,
};

/// Most plans stored; a SET of a new plan beyond this is refused (bounded memory).
pub const MAX_PLANS: usize = 1000;

#[derive(Debug, Clone, PartialEq)]
struct Entry {
    spec: PlanSpecification,
    info: PlanDBInformation,
}

/// The plan store.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlanDb {
    plans: BTreeMap<Vec<u8>, Entry>,
    change_time: f64,
    change_sid: u16,
    change_sname: Plaintext,
}

impl PlanDb {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// The stored plan `plan_id`.
    pub fn get(&self, plan_id: &Plaintext) -> Option<&PlanSpecification> {
        self.plans.get(plan_id.as_bytes()).map(|e| &e.spec)
    }

    /// Number of stored plans.
    pub fn len(&self) -> usize {
        self.plans.len()
    }

    /// True when no plan is stored.
    pub fn is_empty(&self) -> bool {
        self.plans.is_empty()
    }

    /// Stores (or replaces) `spec` under its own plan id, changed by system `sid`
    /// named `sname`. Returns the entry's information and whether it is new, or
    /// `None` (nothing stored) when the store is full.
    pub fn set(
        &mut self,
        spec: PlanSpecification,
        now: f64,
        sid: u16,
        sname: &str,
    ) -> Option<(PlanDBInformation, bool)> {
        let is_new = !self.plans.contains_key(spec.plan_id.as_bytes());
        if self.plans.len() >= MAX_PLANS && is_new {
            return None;
        }
        let mut payload = Vec::new();
        // A plan too large to encode was already refused by the codec on the way in.
        let _ = Message::PlanSpecification(spec.clone()).encode_payload(&mut payload);
        let info = PlanDBInformation {
            plan_id: spec.plan_id.clone(),
            plan_size: u16::try_from(payload.len()).unwrap_or(u16::MAX),
            change_time: now,
            change_sid: sid,
            change_sname: sname.into(),
            md5: md5::compute(&payload).0.to_vec(),
        };
        self.plans.insert(
            spec.plan_id.as_bytes().to_vec(),
            Entry {
                spec,
                info: info.clone(),
            },
        );
        self.touch(now, sid);
        self.change_sname = sname.into();
        Some((info, is_new))
    }

    /// DUNE's reply text for a SET.
    pub fn set_info(is_new: bool) -> &'static str {
        if is_new {
            "OK (new entry)"
        } else {
            "OK (updated)"
        }
    }

    fn touch(&mut self, now: f64, sid: u16) {
        self.change_time = now;
        self.change_sid = sid;
    }

    /// The database summary; `detailed` adds the per-plan list (GET_DSTATE).
    pub fn state(&self, detailed: bool) -> PlanDBState {
        let mut all = Vec::with_capacity(self.plans.len().saturating_mul(16));
        for e in self.plans.values() {
            all.extend_from_slice(&e.info.md5);
        }
        let plan_size: u32 = self
            .plans
            .values()
            .map(|e| u32::from(e.info.plan_size))
            .sum();
        PlanDBState {
            plan_count: u16::try_from(self.plans.len()).unwrap_or(u16::MAX),
            plan_size,
            change_time: self.change_time,
            change_sid: self.change_sid,
            change_sname: self.change_sname.clone(),
            md5: md5::compute(&all).0.to_vec(),
            plans_info: if detailed {
                self.plans.values().map(|e| e.info.clone()).collect()
            } else {
                Vec::new()
            },
        }
    }

    /// Handles one request from system `src` (named `sname`, empty if unknown);
    /// returns the reply (SUCCESS or FAILURE with a reason), or `None` for anything
    /// that is not a REQUEST.
    pub fn handle(&mut self, req: &PlanDB, src: u16, sname: &str, now: f64) -> Option<PlanDB> {
        if req.r#type != PlanDBType::REQUEST {
            return None;
        }
        let mut reply = PlanDB {
            r#type: PlanDBType::SUCCESS,
            op: req.op,
            request_id: req.request_id,
            plan_id: req.plan_id.clone(),
            arg: None,
            info: Plaintext::new(),
        };
        let fail = |mut r: PlanDB, why: &str| {
            r.r#type = PlanDBType::FAILURE;
            r.info = why.into();
            Some(r)
        };
        match req.op {
            PlanDBOp::SET => match req.arg.as_deref() {
                Some(Message::PlanSpecification(spec)) => {
                    let mut spec = spec.clone();
                    if spec.plan_id != req.plan_id && !req.plan_id.is_empty() {
                        spec.plan_id = req.plan_id.clone();
                    }
                    if spec.plan_id.is_empty() {
                        return fail(reply, "undefined plan id");
                    }
                    reply.plan_id = spec.plan_id.clone();
                    match self.set(spec, now, src, sname) {
                        Some((info, is_new)) => {
                            reply.arg = Some(Box::new(Message::PlanDBInformation(info)));
                            reply.info = Self::set_info(is_new).into();
                            Some(reply)
                        }
                        None => fail(reply, "plan database full"),
                    }
                }
                Some(_) => fail(reply, "argument is not a plan specification"),
                None => fail(reply, "undefined plan"),
            },
            PlanDBOp::DEL => {
                if self.plans.remove(req.plan_id.as_bytes()).is_some() {
                    self.touch(now, src);
                    Some(reply)
                } else {
                    fail(reply, "undefined plan")
                }
            }
            PlanDBOp::GET => match self.plans.get(req.plan_id.as_bytes()) {
                Some(e) => {
                    reply.arg = Some(Box::new(Message::PlanSpecification(e.spec.clone())));
                    Some(reply)
                }
                None => fail(reply, "undefined plan"),
            },
            PlanDBOp::GET_INFO => match self.plans.get(req.plan_id.as_bytes()) {
                Some(e) => {
                    reply.arg = Some(Box::new(Message::PlanDBInformation(e.info.clone())));
                    Some(reply)
                }
                None => fail(reply, "undefined plan"),
            },
            PlanDBOp::CLEAR => {
                self.plans.clear();
                self.touch(now, src);
                Some(reply)
            }
            PlanDBOp::GET_STATE | PlanDBOp::GET_DSTATE => {
                let detailed = req.op == PlanDBOp::GET_DSTATE;
                reply.arg = Some(Box::new(Message::PlanDBState(self.state(detailed))));
                Some(reply)
            }
            _ => fail(reply, "unsupported operation"),
        }
    }
}
