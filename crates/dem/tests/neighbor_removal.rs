//! A rebuild that removes particles (`NeighborList::rebuild_keeping`, the domain limit):
//! every pair and wall history of two kept particles moves with them, those of a removed
//! particle end, the map names the removed as `REMOVED`, and the list is that of a rebuild
//! of the kept particles alone (every pair within r_i + r_j + skin, no other).
use std::collections::HashMap;
use tephra_dem::materials::{Material, MaterialId, MaterialTable};
use tephra_dem::neighbor::{NeighborList, WallCandidates, REMOVED};
use tephra_dem::particles::Particles;
use tephra_dem::prelude::Vector3;
use tephra_dem::walls::{PlaneWall, WallShape};

/// Every listed pair by ids with its history.
fn pairs(list: &NeighborList<[f64; 2]>, p: &Particles) -> HashMap<(u32, u32), [f64; 2]> {
    let mut out = HashMap::new();
    for i in 0..p.len() {
        let (a, h0) = (list.row_start[i] as usize, list.history_start[i] as usize);
        for k in a..list.row_start[i + 1] as usize {
            let j = list.partner[k] as usize;
            let h = h0 + k - a;
            let history = if h < list.history_start[i + 1] as usize {
                list.history[h]
            } else {
                [0.0; 2]
            };
            let (x, y) = (p.id[i].min(p.id[j]), p.id[i].max(p.id[j]));
            out.insert((x, y), history);
        }
    }
    out
}

#[test]
fn removal_keeps_the_histories_of_the_kept_and_ends_the_others() {
    let materials = MaterialTable::new(vec![Material::new(1e7, 0.3, 2500.0).unwrap()]);
    // a 6 × 6 × 2 block of touching spheres (r = 1) on a floor at z = 0
    let mut p = Particles::default();
    for k in 0..72 {
        let x = Vector3::new((k % 6) as f64, (k / 6 % 6) as f64, (k / 36) as f64) * 1.95
            + Vector3::new(0.0, 0.0, 1.0);
        p.push(x, Vector3::zeros(), 1.0, MaterialId(0), &materials);
    }
    let floor = [WallShape::Plane(PlaneWall {
        point: Vector3::zeros(),
        normal: Vector3::new(0.0, 0.0, 1.0),
        velocity: Vector3::zeros(),
    })];
    let mut walls = vec![WallCandidates::<[f64; 2]>::default()];
    let mut list = NeighborList::<[f64; 2]>::new(0.4);
    list.rebuild(&mut p, &floor, &mut walls, 1.0);
    // every pair and wall contact holds a history naming it
    for i in 0..p.len() {
        let (a, h0) = (list.row_start[i] as usize, list.history_start[i] as usize);
        for h in h0..list.history_start[i + 1] as usize {
            let j = list.partner[a + h - h0] as usize;
            list.history[h] = [
                p.id[i].min(p.id[j]) as f64 + 1.0,
                p.id[i].max(p.id[j]) as f64 + 1.0,
            ];
        }
    }
    let floor_contacts = &mut walls[0];
    for (h, &i) in floor_contacts
        .history
        .iter_mut()
        .zip(&floor_contacts.particle)
    {
        *h = [p.id[i as usize] as f64 + 1.0, -1.0];
    }
    let before = pairs(&list, &p);
    let wall_before = walls[0].particle.len();
    // remove the ids divisible by 5
    let ids = p.id.clone();
    let keep: Vec<bool> = ids.iter().map(|id| id % 5 != 0).collect();
    let map = list.rebuild_keeping(&mut p, &floor, &mut walls, 1.0, Some(&keep));
    assert_eq!(p.len(), 72 - 15);
    for (old, &id) in ids.iter().enumerate() {
        if id % 5 == 0 {
            assert_eq!(map[old], REMOVED, "id {id}");
        } else {
            assert_eq!(p.id[map[old] as usize], id);
        }
    }
    let after = pairs(&list, &p);
    // exactly the pairs of the kept particles within the skin, each with its history
    let mut expected = 0;
    for (&(a, b), h) in &before {
        if a % 5 != 0 && b % 5 != 0 {
            expected += 1;
            assert_eq!(after.get(&(a, b)), Some(h), "pair ({a}, {b})");
        }
    }
    assert_eq!(after.len(), expected);
    // of the 156 face-neighbour pairs (5·6·2 along x and y, 36 along z)
    assert_eq!(before.len(), 156);
    assert!(expected > 50, "{expected} kept pairs");
    // the floor's candidates are the bottom layer (ids 0–35, within r + skin of it), 8 of
    // them removed; the others keep their histories, each naming its particle
    assert_eq!((wall_before, walls[0].particle.len()), (36, 28));
    for (k, &i) in walls[0].particle.iter().enumerate() {
        assert_eq!(walls[0].history[k], [p.id[i as usize] as f64 + 1.0, -1.0]);
    }
}
