//! Per-thread reuse of a solve's layout and LM buffers between solves of the
//! same structure.
//!
//! A Python loop or a batch solves many problems of one hand with the same
//! fingers and grasp types: their [`Layout`] is the same (it depends on the
//! hand, the finger and grasp type of each contact, whether the wrist is
//! free and, with collision avoidance, the hand's collision model and whether
//! self-collisions are avoided, and here on nothing else: problems with held
//! joints or a rest posture are not pooled; obstacles take no part in the
//! layout), and their [`LmWorkspace`] has
//! the same shapes. Building both costs about a tenth of a short solve
//! (allocations mostly), so the last few are kept per thread and handed to the
//! next solve of the same structure: the layout as it is (it is never
//! modified), the workspace reset by [`LmWorkspace::renew`] to the values a new
//! one holds. Results are bit-identical to building them anew.

use std::cell::RefCell;
use std::sync::Arc;

use crate::collision::HandCollision;
use crate::model::contact::GraspType;
use crate::model::hand::Hand;
use crate::problem::grasp_problem::GraspProblem;
use crate::solver::layout::Layout;
use crate::solver::lm::LmWorkspace;

/// Structures kept per thread (the least recently returned is dropped).
const CAPACITY: usize = 4;
/// Largest layout kept (its workspace holds about `3 · 8 · n²` bytes: 100 kB).
const MAX_POOLED_VARIABLES: usize = 64;

/// What a layout is built from: the hand, each contact's finger and grasp
/// type, whether the wrist is free, and with collision avoidance the
/// collision model (kept alive here, so that its address is never another
/// model's) and whether self-collisions are avoided.
#[derive(Debug, Clone)]
struct Key {
    hand: u64,
    contacts: Vec<(usize, GraspType)>,
    wrist_free: bool,
    avoidance: Option<(Arc<HandCollision>, bool)>,
}

/// The collision model and self-collision setting of `problem`'s avoidance, if it avoids.
fn avoidance(problem: &GraspProblem) -> Option<(&Arc<HandCollision>, bool)> {
    problem
        .collision
        .as_deref()
        .filter(|scene| scene.settings().avoid)
        .map(|scene| (&scene.model, scene.settings().self_collision))
}

impl Key {
    /// True when `problem` (without held joints or rest posture) on `hand`
    /// has this structure.
    fn matches(&self, hand: &Hand, problem: &GraspProblem) -> bool {
        let same_avoidance = match (&self.avoidance, avoidance(problem)) {
            (None, None) => true,
            (Some((model, own)), Some((other, theirs))) => {
                Arc::ptr_eq(model, other) && *own == theirs
            }
            _ => false,
        };
        self.hand == hand.id.0
            && same_avoidance
            && self.wrist_free == problem.fixed_wrist.is_none()
            && self.contacts.len() == problem.contacts.len()
            && self
                .contacts
                .iter()
                .zip(&problem.contacts)
                .all(|(&(finger, grasp), c)| finger == c.finger && grasp == c.grasp)
    }
}

/// A kept layout and workspace (boxed: handing them over moves two pointers).
struct Entry {
    key: Key,
    layout: Box<Layout>,
    workspace: Option<Box<LmWorkspace>>,
}

thread_local! {
    static POOL: RefCell<Vec<Entry>> = const { RefCell::new(Vec::new()) };
}

/// The layout of a solve, and the workspace of an earlier solve of the same
/// structure on this thread; both go back to the thread's pool when dropped.
pub(crate) struct Pooled {
    key: Option<Key>,
    /// The solve's layout (as [`Layout::new`] builds it); `None` once returned.
    layout: Option<Box<Layout>>,
    /// A workspace to [`LmWorkspace::renew`] for this layout, if one was kept.
    spare: Option<Box<LmWorkspace>>,
    /// The solve's workspace once made; returned to the pool with the layout.
    workspace: Option<Box<LmWorkspace>>,
}

impl Pooled {
    /// The layout of `problem` on `hand`: a kept one of the same structure, or a new one.
    pub(crate) fn take(hand: &Hand, problem: &GraspProblem) -> Self {
        let plain = problem.held.is_empty() && problem.rest.is_none();
        if !plain {
            return Self {
                key: None,
                layout: Some(Box::new(Layout::new(hand, problem))),
                spare: None,
                workspace: None,
            };
        }
        let kept = POOL.with_borrow_mut(|pool| {
            let at = pool.iter().position(|e| e.key.matches(hand, problem))?;
            Some(pool.remove(at))
        });
        if let Some(entry) = kept {
            return Self {
                key: Some(entry.key),
                layout: Some(entry.layout),
                spare: entry.workspace,
                workspace: None,
            };
        }
        let layout = Box::new(Layout::new(hand, problem));
        let key = (layout.n_vars <= MAX_POOLED_VARIABLES).then(|| Key {
            hand: hand.id.0,
            contacts: problem
                .contacts
                .iter()
                .map(|c| (c.finger, c.grasp))
                .collect(),
            wrist_free: problem.fixed_wrist.is_none(),
            avoidance: avoidance(problem).map(|(model, own)| (Arc::clone(model), own)),
        });
        Self {
            key,
            layout: Some(layout),
            spare: None,
            workspace: None,
        }
    }

    /// The layout; the solve's workspace (to be made once, see
    /// [`LmWorkspace::renew`]); and the kept workspace to make it from.
    #[allow(clippy::type_complexity)]
    pub(crate) fn parts(
        &mut self,
    ) -> (
        &Layout,
        &mut Option<Box<LmWorkspace>>,
        &mut Option<Box<LmWorkspace>>,
    ) {
        let layout = self
            .layout
            .as_deref()
            .unwrap_or_else(|| unreachable!("the layout is only taken by drop"));
        (layout, &mut self.workspace, &mut self.spare)
    }
}

impl Drop for Pooled {
    fn drop(&mut self) {
        let (Some(key), Some(layout)) = (self.key.take(), self.layout.take()) else {
            return;
        };
        let entry = Entry {
            key,
            layout,
            workspace: self.workspace.take().or_else(|| self.spare.take()),
        };
        // `try_with`: nothing is kept while the thread's locals are being destroyed.
        let _ = POOL.try_with(|pool| {
            let mut pool = pool.borrow_mut();
            if pool.len() >= CAPACITY {
                pool.remove(0);
            }
            pool.push(entry);
        });
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use std::sync::Arc;

    use nalgebra::{Isometry3, Vector3};

    use crate::collision::{
        CollisionScene, CollisionSettings, HandCollision, ObjectMesh, Obstacle,
    };
    use crate::model::contact::GraspType;
    use crate::problem::generate::reachable;
    use crate::problem::grasp_problem::GraspProblem;
    use crate::{solve, Hand, Initial, Objective, SolveOptions};

    /// A solve's answer, every float to the bit (`Debug` prints them exactly).
    fn answer(hand: &Hand, problem: &GraspProblem, options: &SolveOptions) -> String {
        let s = solve(hand, problem, options, &Initial::default(), 7).unwrap();
        format!("{s:?}")
    }

    #[test]
    fn reused_buffers_give_the_answers_of_new_ones() {
        let hand = Hand::dlr_hand2();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let plain = SolveOptions::default();
        let refined = SolveOptions {
            objective: Objective {
                joint_margin: 1.0,
                force: 0.0,
            },
            ..SolveOptions::default()
        };
        // An obstacle only checked after the solve (pooled like no obstacle),
        // and the same avoided (pooled by the collision model).
        let model = Arc::new(HandCollision::new(&hand).unwrap());
        let (v, t) = crate::collision::test_shapes::closed_box(Vector3::repeat(0.02));
        let mesh = Arc::new(ObjectMesh::new("box", &v, &t).unwrap());
        let mut cases = Vec::new();
        for (fingers, grasp) in [
            (vec![0, 1], GraspType::Pinch),
            (vec![0, 1, 2], GraspType::Precision),
            (vec![0, 1], GraspType::Precision),
        ] {
            for options in [plain, refined] {
                let grasps = vec![grasp; fingers.len()];
                let g = reachable(&hand, &fingers, &grasps, &mut rng).unwrap();
                let names: Vec<&str> = fingers.iter().map(|&f| hand.finger_names()[f]).collect();
                let problem =
                    GraspProblem::new(&hand, &g.points, &g.normals, &names, &g.grasp).unwrap();
                let a = Vector3::from(g.points[0]);
                let obstacle = Obstacle {
                    mesh: Arc::clone(&mesh),
                    pose: Isometry3::translation(a.x, a.y, a.z),
                };
                let scene = CollisionScene::new(
                    &hand,
                    Arc::clone(&model),
                    vec![obstacle],
                    CollisionSettings::default(),
                )
                .unwrap();
                let avoiding = CollisionScene::new(
                    &hand,
                    Arc::clone(&model),
                    scene.obstacles().to_vec(),
                    CollisionSettings {
                        avoid: true,
                        ..CollisionSettings::default()
                    },
                )
                .unwrap();
                let checked = problem.clone().with_collision_scene(Arc::new(scene));
                let avoided = problem.clone().with_collision_scene(Arc::new(avoiding));
                cases.push((problem, options));
                cases.push((checked, options));
                cases.push((avoided, options));
            }
        }
        // Each on a thread of its own: new buffers.
        let fresh: Vec<String> = cases
            .iter()
            .map(|(p, o)| std::thread::scope(|s| s.spawn(|| answer(&hand, p, o)).join().unwrap()))
            .collect();
        // All on this thread, twice over: buffers of earlier solves of each structure.
        for _ in 0..2 {
            for ((p, o), want) in cases.iter().zip(&fresh) {
                assert_eq!(&answer(&hand, p, o), want);
            }
        }
    }
}
