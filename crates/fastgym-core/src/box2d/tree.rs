//! `b2DynamicTree` as Box2D 2.3.0 keeps it, for the node ids it hands out: a proxy's id is
//! the node its leaf gets, and which node that is depends on the tree's whole history (the
//! free list of nodes freed by destroyed proxies and by the parents `RemoveLeaf` drops, the
//! sibling `InsertLeaf` picks by its perimeter costs, the rotations of `Balance`). Those ids
//! order the broad phase's pairs, hence the contacts, so the tree is kept node for node
//! and in float32 as Box2D computes it (no fused multiply-adds: Rust never contracts).
//!
//! The tree is not queried: the broad phase finds its pairs by testing the leaves' fat
//! boxes (the same pairs, which are then sorted by id).

use super::math::{v2, Aabb, Vec2};
use super::snapshot::{Reader, Words};

/// `b2_nullNode`.
pub const NULL: u16 = u16::MAX;
const AABB_EXTENSION: f32 = 0.1;
const AABB_MULTIPLIER: f32 = 2.0;

/// `b2TreeNode`: a leaf (height 0, `fixture` its proxy's fixture), an internal node
/// (height 1 or more) or a free node (height -1, `parent` the next free node, as Box2D's
/// union of `parent` and `next`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    pub aabb: Aabb,
    pub fixture: u16,
    parent: u16,
    child1: u16,
    child2: u16,
    height: i32,
}

impl Default for Node {
    fn default() -> Self {
        Node { aabb: Aabb::default(), fixture: 0, parent: NULL, child1: NULL, child2: NULL, height: -1 }
    }
}

impl Node {
    /// Whether the node is a proxy's leaf.
    #[inline(always)]
    pub fn is_leaf(&self) -> bool {
        self.height == 0
    }
}

/// `b2AABB::GetPerimeter`.
#[inline(always)]
fn perimeter(a: &Aabb) -> f32 {
    let wx = a.upper.x - a.lower.x;
    let wy = a.upper.y - a.lower.y;
    2.0 * (wx + wy)
}

/// `b2DynamicTree` with room for `N` nodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tree<const N: usize> {
    pub nodes: [Node; N],
    root: u16,
    /// The head of the free list of nodes once used; nodes never used follow it in id
    /// order (as Box2D's pool, built and grown as an ascending free list, hands them out).
    free_list: u16,
    /// How many nodes were ever used (`nodes[..used]`).
    used: u16,
    /// `m_nodeCount`: the nodes in the tree.
    count: u16,
}

impl<const N: usize> Default for Tree<N> {
    fn default() -> Self {
        Tree { nodes: [Node::default(); N], root: NULL, free_list: NULL, used: 0, count: 0 }
    }
}

impl<const N: usize> Tree<N> {
    /// The nodes ever used (leaves among them are the proxies).
    #[inline(always)]
    pub fn nodes(&self) -> &[Node] {
        &self.nodes[..usize::from(self.used)]
    }

    /// Whether `n` more proxies fit (each takes a leaf and at most one parent).
    pub fn has_room(&self, n: usize) -> bool {
        usize::from(self.count) + 2 * n <= N
    }

    #[inline(always)]
    fn node(&mut self, i: u16) -> &mut Node {
        &mut self.nodes[usize::from(i)]
    }

    /// `AllocateNode` (the caller checked [`Tree::has_room`]).
    fn allocate(&mut self) -> u16 {
        let id = if self.free_list != NULL {
            let id = self.free_list;
            self.free_list = self.nodes[usize::from(id)].parent;
            id
        } else {
            self.used += 1;
            self.used - 1
        };
        *self.node(id) = Node { height: 0, ..Node::default() };
        self.count += 1;
        id
    }

    /// `FreeNode`.
    fn free(&mut self, id: u16) {
        let head = self.free_list;
        let n = self.node(id);
        n.parent = head;
        n.height = -1;
        self.free_list = id;
        self.count -= 1;
    }

    /// `CreateProxy`: a leaf with `aabb` fattened by `b2_aabbExtension`.
    pub fn create_proxy(&mut self, aabb: &Aabb, fixture: u16) -> u16 {
        let id = self.allocate();
        let r = v2(AABB_EXTENSION, AABB_EXTENSION);
        let n = self.node(id);
        n.aabb = Aabb { lower: aabb.lower - r, upper: aabb.upper + r };
        n.fixture = fixture;
        self.insert_leaf(id);
        id
    }

    /// `DestroyProxy`.
    pub fn destroy_proxy(&mut self, id: u16) {
        self.remove_leaf(id);
        self.free(id);
    }

    /// `MoveProxy`: false if the fat box still contains `aabb`, else the leaf is
    /// reinserted with a new fat box (extended, and stretched by the displacement).
    pub fn move_proxy(&mut self, id: u16, aabb: &Aabb, displacement: Vec2) -> bool {
        if self.nodes[usize::from(id)].aabb.contains(aabb) {
            return false;
        }
        self.remove_leaf(id);
        let r = v2(AABB_EXTENSION, AABB_EXTENSION);
        let mut b = Aabb { lower: aabb.lower - r, upper: aabb.upper + r };
        let d = AABB_MULTIPLIER * displacement;
        if d.x < 0.0 {
            b.lower.x += d.x;
        } else {
            b.upper.x += d.x;
        }
        if d.y < 0.0 {
            b.lower.y += d.y;
        } else {
            b.upper.y += d.y;
        }
        self.node(id).aabb = b;
        self.insert_leaf(id);
        true
    }

    /// The cost of descending into `child` with a leaf of box `leaf`.
    #[inline(always)]
    fn descend_cost(&self, child: u16, leaf: &Aabb, inheritance: f32) -> f32 {
        let c = &self.nodes[usize::from(child)];
        let combined = perimeter(&Aabb::combine(leaf, &c.aabb));
        if c.is_leaf() {
            combined + inheritance
        } else {
            (combined - perimeter(&c.aabb)) + inheritance
        }
    }

    /// Refits `index` and its ancestors (balancing each), as `InsertLeaf` and `RemoveLeaf`
    /// walk back up.
    fn refit_from(&mut self, mut index: u16) {
        while index != NULL {
            index = self.balance(index);
            let n = self.nodes[usize::from(index)];
            let (c1, c2) = (self.nodes[usize::from(n.child1)], self.nodes[usize::from(n.child2)]);
            let node = self.node(index);
            node.height = 1 + c1.height.max(c2.height);
            node.aabb = Aabb::combine(&c1.aabb, &c2.aabb);
            index = node.parent;
        }
    }

    /// `InsertLeaf`.
    fn insert_leaf(&mut self, leaf: u16) {
        if self.root == NULL {
            self.root = leaf;
            self.node(leaf).parent = NULL;
            return;
        }
        let leaf_aabb = self.nodes[usize::from(leaf)].aabb;
        let mut index = self.root;
        while !self.nodes[usize::from(index)].is_leaf() {
            let n = self.nodes[usize::from(index)];
            let area = perimeter(&n.aabb);
            let combined_area = perimeter(&Aabb::combine(&n.aabb, &leaf_aabb));
            let cost = 2.0 * combined_area;
            let inheritance = 2.0 * (combined_area - area);
            let cost1 = self.descend_cost(n.child1, &leaf_aabb, inheritance);
            let cost2 = self.descend_cost(n.child2, &leaf_aabb, inheritance);
            if cost < cost1 && cost < cost2 {
                break;
            }
            index = if cost1 < cost2 { n.child1 } else { n.child2 };
        }
        let sibling = index;
        let old_parent = self.nodes[usize::from(sibling)].parent;
        let new_parent = self.allocate();
        let sib = self.nodes[usize::from(sibling)];
        *self.node(new_parent) = Node {
            aabb: Aabb::combine(&leaf_aabb, &sib.aabb),
            fixture: 0,
            parent: old_parent,
            child1: sibling,
            child2: leaf,
            height: sib.height + 1,
        };
        if old_parent != NULL {
            let op = self.node(old_parent);
            if op.child1 == sibling {
                op.child1 = new_parent;
            } else {
                op.child2 = new_parent;
            }
        } else {
            self.root = new_parent;
        }
        self.node(sibling).parent = new_parent;
        self.node(leaf).parent = new_parent;
        self.refit_from(new_parent);
    }

    /// `RemoveLeaf`.
    fn remove_leaf(&mut self, leaf: u16) {
        if leaf == self.root {
            self.root = NULL;
            return;
        }
        let parent = self.nodes[usize::from(leaf)].parent;
        let p = self.nodes[usize::from(parent)];
        let grand_parent = p.parent;
        let sibling = if p.child1 == leaf { p.child2 } else { p.child1 };
        if grand_parent != NULL {
            let gp = self.node(grand_parent);
            if gp.child1 == parent {
                gp.child1 = sibling;
            } else {
                gp.child2 = sibling;
            }
            self.node(sibling).parent = grand_parent;
            self.free(parent);
            self.refit_from(grand_parent);
        } else {
            self.root = sibling;
            self.node(sibling).parent = NULL;
            self.free(parent);
        }
    }

    /// Points `a`'s parent (or the root) at `to` instead of `a`.
    fn replace_child(&mut self, parent: u16, a: u16, to: u16) {
        if parent != NULL {
            let p = self.node(parent);
            if p.child1 == a {
                p.child1 = to;
            } else {
                p.child2 = to;
            }
        } else {
            self.root = to;
        }
    }

    /// `Balance`: a left or right rotation if node `ia` is imbalanced; the subtree's new
    /// root.
    fn balance(&mut self, ia: u16) -> u16 {
        let a = self.nodes[usize::from(ia)];
        if a.is_leaf() || a.height < 2 {
            return ia;
        }
        let (ib, ic) = (a.child1, a.child2);
        let (b, c) = (self.nodes[usize::from(ib)], self.nodes[usize::from(ic)]);
        let balance = c.height - b.height;
        if balance > 1 {
            // Rotate C up.
            self.rotate_up(ia, ic, ib, false)
        } else if balance < -1 {
            // Rotate B up.
            self.rotate_up(ia, ib, ic, true)
        } else {
            ia
        }
    }

    /// One of `Balance`'s rotations: the child `iu` of `ia` (its first child if `first`,
    /// else its second) takes `ia`'s place; `ia` keeps its other child `io` and takes the
    /// lower of `iu`'s children, `iu` keeps the higher.
    fn rotate_up(&mut self, ia: u16, iu: u16, io: u16, first: bool) -> u16 {
        let a_parent = self.nodes[usize::from(ia)].parent;
        let u = self.nodes[usize::from(iu)];
        let (i_f, i_g) = (u.child1, u.child2);
        // Swap A and U.
        {
            let un = self.node(iu);
            un.child1 = ia;
            un.parent = a_parent;
        }
        self.node(ia).parent = iu;
        self.replace_child(a_parent, ia, iu);
        let (f, g) = (self.nodes[usize::from(i_f)], self.nodes[usize::from(i_g)]);
        let (keep, give) = if f.height > g.height { (i_f, i_g) } else { (i_g, i_f) };
        let o = self.nodes[usize::from(io)];
        let (kn, gn) = (self.nodes[usize::from(keep)], self.nodes[usize::from(give)]);
        self.node(iu).child2 = keep;
        {
            let an = self.node(ia);
            if first {
                an.child1 = give;
            } else {
                an.child2 = give;
            }
            an.aabb = Aabb::combine(&o.aabb, &gn.aabb);
            an.height = 1 + o.height.max(gn.height);
        }
        self.node(give).parent = ia;
        let an = self.nodes[usize::from(ia)];
        let un = self.node(iu);
        un.aabb = Aabb::combine(&an.aabb, &kn.aabb);
        un.height = 1 + an.height.max(kn.height);
        iu
    }

    /// Whether the tree read back is one `b2DynamicTree` could have: from the root, every
    /// internal node's children point back at it and its height is one more than theirs',
    /// leaves have height 0, and the nodes reached and the free list (free nodes only) are
    /// all the nodes used, each once (a corrupt pickle is refused rather than a panic or a
    /// loop in a later step).
    fn links_fit(&self) -> bool {
        let used = usize::from(self.used);
        if used > N || usize::from(self.count) > used {
            return false;
        }
        let mut seen = vec![false; used];
        let mut visit = |i: u16| -> bool {
            let i = usize::from(i);
            i < used && !std::mem::replace(&mut seen[i], true)
        };
        let mut reached = 0usize;
        if self.root != NULL {
            if !visit(self.root) || self.nodes[usize::from(self.root)].parent != NULL {
                return false;
            }
            let mut stack = vec![self.root];
            while let Some(i) = stack.pop() {
                reached += 1;
                let n = self.nodes[usize::from(i)];
                if n.height == 0 {
                    continue;
                }
                if n.height < 0 || !visit(n.child1) || !visit(n.child2) {
                    return false;
                }
                let (c1, c2) = (self.nodes[usize::from(n.child1)], self.nodes[usize::from(n.child2)]);
                if c1.parent != i || c2.parent != i || n.height != 1 + c1.height.max(c2.height) {
                    return false;
                }
                stack.extend([n.child1, n.child2]);
            }
        }
        let mut free = self.free_list;
        while free != NULL {
            if !visit(free) || self.nodes[usize::from(free)].height != -1 {
                return false;
            }
            free = self.nodes[usize::from(free)].parent;
        }
        reached == usize::from(self.count) && seen.iter().all(|&s| s)
    }
}

crate::box2d::snapshot::words_struct!(Node { aabb, fixture, parent, child1, child2, height });

impl<const N: usize> Words for Tree<N> {
    fn put(&self, out: &mut Vec<u32>) {
        let Tree { nodes, root, free_list, used, count } = self;
        nodes.put(out);
        root.put(out);
        free_list.put(out);
        used.put(out);
        count.put(out);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let t = Tree {
            nodes: Words::take(r)?,
            root: Words::take(r)?,
            free_list: Words::take(r)?,
            used: Words::take(r)?,
            count: Words::take(r)?,
        };
        t.links_fit().then_some(t)
    }
}
