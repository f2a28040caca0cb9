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
    Fixture { def, body, proxy };
    ProxyEntry { fat, fixture, used };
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

words_struct! {
    World {
        gravity, bodies, body_list, fixtures, fixture_count, contacts, contact_used, contact_list, joints,
        joint_list, proxies, node_count, move_buffer, new_fixture, inv_dt0, step_complete, events,
        event_count, events_overflowed,
    } where indices_fit
}

/// Whether every index in a world read back points into its storage.
fn indices_fit(w: &World) -> bool {
    let below = |items: &[u8], n: usize| items.iter().all(|&i| usize::from(i) < n);
    let bodies_ok = w.bodies.iter().all(|b| {
        b.island_index < MAX_BODIES
            && below(b.fixtures.as_slice(), MAX_FIXTURES)
            && below(b.contacts.as_slice(), MAX_CONTACTS)
            && below(b.joints.as_slice(), MAX_JOINTS)
    });
    let fixtures_ok = w.fixtures.iter().all(|f| usize::from(f.body) < MAX_BODIES && usize::from(f.proxy) < MAX_PROXIES);
    let contacts_ok =
        w.contacts.iter().all(|c| usize::from(c.fixture_a) < MAX_FIXTURES && usize::from(c.fixture_b) < MAX_FIXTURES);
    let joints_ok = w.joints.iter().all(|j| {
        usize::from(j.def.body_a) < MAX_BODIES
            && usize::from(j.def.body_b) < MAX_BODIES
            && j.index_a < MAX_BODIES
            && j.index_b < MAX_BODIES
    });
    let events_ok =
        w.events.iter().flatten().all(|e| usize::from(e.body_a) < MAX_BODIES && usize::from(e.body_b) < MAX_BODIES);
    bodies_ok
        && fixtures_ok
        && contacts_ok
        && joints_ok
        && events_ok
        && w.proxies.iter().all(|p| usize::from(p.fixture) < MAX_FIXTURES)
        && below(w.body_list.as_slice(), MAX_BODIES)
        && below(w.contact_list.as_slice(), MAX_CONTACTS)
        && below(w.joint_list.as_slice(), MAX_JOINTS)
        && below(w.move_buffer.as_slice(), MAX_PROXIES)
        && w.fixture_count <= MAX_FIXTURES
        && w.node_count <= MAX_PROXIES
        && w.event_count <= w.events.len()
}
