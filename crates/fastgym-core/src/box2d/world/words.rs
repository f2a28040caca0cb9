//! The world's types as words ([`crate::box2d::snapshot`]): here, beside `world.rs`, because
//! they name its private fields. A world read back is checked so that every index in it
//! points into its storage (a corrupt pickle is refused, never a panic in a later step).

use super::*;
use crate::box2d::snapshot::{words_enum, words_struct, Reader, Words};

impl<const N: usize> Words for List<N> {
    fn put(&self, out: &mut Vec<u32>) {
        let List { len, items } = self;
        len.put(out);
        items.put(out);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let l = List { len: Words::take(r)?, items: Words::take(r)? };
        (usize::from(l.len) <= N).then_some(l)
    }
}

words_enum!(BodyType { Static, Dynamic });
words_enum!(LimitState { Inactive, AtLower, AtUpper, Equal });

words_struct! {
    Body {
        kind, awake, island, xf, sweep, linear_velocity, angular_velocity, force, torque, sleep_time, mass,
        inv_mass, inertia, inv_i, island_index, fixtures, contacts, joints, used,
    };
    FixtureDef { shape, density, friction, restitution, category_bits, mask_bits };
    Fixture { def, body, proxy, used };
    Contact { fixture_a, fixture_b, flags, manifold, friction, restitution, toi_count, toi };
    ContactEvent { begin, body_a, body_b };
    RevoluteDef {
        body_a, body_b, local_anchor_a, local_anchor_b, reference_angle, lower_angle, upper_angle,
        max_motor_torque, motor_speed, enable_limit, enable_motor,
    };
    Revolute {
        def, impulse, motor_impulse, limit_state, island, index_a, index_b, r_a, r_b, local_center_a,
        local_center_b, inv_mass_a, inv_mass_b, inv_i_a, inv_i_b, mass, motor_mass,
    };
}

/// `World`'s words, every field named (as `words_struct!` names them, for any storage size).
impl<const NB: usize, const NF: usize, const NC: usize, const NJ: usize, const NP: usize> Words
    for World<NB, NF, NC, NJ, NP>
{
    fn put(&self, out: &mut Vec<u32>) {
        let World {
            gravity,
            bodies,
            body_list,
            fixtures,
            fixture_count,
            contacts,
            contact_used,
            contact_list,
            joints,
            joint_list,
            tree,
            move_buffer,
            new_fixture,
            inv_dt0,
            step_complete,
            events,
            event_count,
            events_overflowed,
        } = self;
        gravity.put(out);
        bodies.put(out);
        body_list.put(out);
        fixtures.put(out);
        fixture_count.put(out);
        contacts.put(out);
        contact_used.put(out);
        contact_list.put(out);
        joints.put(out);
        joint_list.put(out);
        tree.put(out);
        move_buffer.put(out);
        new_fixture.put(out);
        inv_dt0.put(out);
        step_complete.put(out);
        events.put(out);
        event_count.put(out);
        events_overflowed.put(out);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let w = World {
            gravity: Words::take(r)?,
            bodies: Words::take(r)?,
            body_list: Words::take(r)?,
            fixtures: Words::take(r)?,
            fixture_count: Words::take(r)?,
            contacts: Words::take(r)?,
            contact_used: Words::take(r)?,
            contact_list: Words::take(r)?,
            joints: Words::take(r)?,
            joint_list: Words::take(r)?,
            tree: Words::take(r)?,
            move_buffer: Words::take(r)?,
            new_fixture: Words::take(r)?,
            inv_dt0: Words::take(r)?,
            step_complete: Words::take(r)?,
            events: Words::take(r)?,
            event_count: Words::take(r)?,
            events_overflowed: Words::take(r)?,
        };
        indices_fit(&w).then_some(w)
    }
}

/// Whether every index in a world read back points into its storage.
fn indices_fit<const NB: usize, const NF: usize, const NC: usize, const NJ: usize, const NP: usize>(
    w: &World<NB, NF, NC, NJ, NP>,
) -> bool {
    let below = |items: &[u16], n: usize| items.iter().all(|&i| usize::from(i) < n);
    let bodies_ok = w.bodies.iter().all(|b| {
        b.island_index < NB
            && below(b.fixtures.as_slice(), NF)
            && below(b.contacts.as_slice(), NC)
            && below(b.joints.as_slice(), NJ)
    });
    let fixtures_ok = w.fixtures.iter().all(|f| usize::from(f.body) < NB && usize::from(f.proxy) < NP);
    let contacts_ok = w.contacts.iter().all(|c| usize::from(c.fixture_a) < NF && usize::from(c.fixture_b) < NF);
    let joints_ok = w
        .joints
        .iter()
        .all(|j| usize::from(j.def.body_a) < NB && usize::from(j.def.body_b) < NB && j.index_a < NB && j.index_b < NB);
    let events_ok = w.events.iter().flatten().all(|e| usize::from(e.body_a) < NB && usize::from(e.body_b) < NB);
    bodies_ok
        && fixtures_ok
        && contacts_ok
        && joints_ok
        && events_ok
        && w.tree.nodes().iter().all(|n| !n.is_leaf() || usize::from(n.fixture) < NF)
        && w.fixtures.iter().enumerate().all(|(i, f)| {
            !f.used
                || w.tree.nodes().get(usize::from(f.proxy)).is_some_and(|n| n.is_leaf() && usize::from(n.fixture) == i)
        })
        && w.move_buffer.as_slice().iter().all(|&p| w.tree.nodes().get(usize::from(p)).is_some_and(|n| n.is_leaf()))
        && below(w.body_list.as_slice(), NB)
        && below(w.contact_list.as_slice(), NC)
        && below(w.joint_list.as_slice(), NJ)
        && below(w.move_buffer.as_slice(), NP)
        && w.fixture_count <= NF
        && w.event_count <= w.events.len()
}
