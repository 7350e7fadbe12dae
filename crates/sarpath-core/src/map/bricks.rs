//! Hashed 8 x 8 x 8 bricks of cells: storage that grows with the observed
//! volume, not with the volume the keys can address.
//!
//! A beam crosses a brick in a few consecutive cells, so callers keep the
//! last brick they used (`Cursor`) and hash once per brick, not per cell.

use hashbrown::HashMap;

use super::key::Key;

/// Cells per brick side (a depth-13 node of OctoMap's tree).
pub const SIDE: usize = 8;
pub const SHIFT: u32 = 3;
pub const CELLS: usize = SIDE * SIDE * SIDE;

/// The brick holding a cell, three 13-bit brick indices in one word.
#[inline]
pub fn brick_of(key: Key) -> u64 {
    (key[0] >> SHIFT) as u64 | ((key[1] >> SHIFT) as u64) << 13 | ((key[2] >> SHIFT) as u64) << 26
}

/// A cell's place inside its brick, x fastest.
#[inline]
pub fn cell_of(key: Key) -> usize {
    (key[0] as usize & 7) | (key[1] as usize & 7) << 3 | (key[2] as usize & 7) << 6
}

/// The first (lowest) key of a brick.
#[inline]
pub fn brick_origin(brick: u64) -> Key {
    let mask = (1u64 << 13) - 1;
    [(brick & mask) as u16, ((brick >> 13) & mask) as u16, ((brick >> 26) & mask) as u16].map(|b| b << SHIFT)
}

/// The key of cell `cell` in the brick whose first key is `origin`.
#[inline]
pub fn cell_key(origin: Key, cell: usize) -> Key {
    [origin[0] + (cell & 7) as u16, origin[1] + ((cell >> 3) & 7) as u16, origin[2] + (cell >> 6) as u16]
}

/// Bricks of type `B` by brick index, in insertion order.
#[derive(Clone, Debug)]
pub struct BrickTable<B> {
    slots: HashMap<u64, u32>,
    bricks: Vec<(u64, B)>,
}

impl<B> Default for BrickTable<B> {
    fn default() -> Self {
        Self { slots: HashMap::new(), bricks: Vec::new() }
    }
}

impl<B> BrickTable<B> {
    pub fn len(&self) -> usize {
        self.bricks.len()
    }

    #[inline]
    pub fn slot(&self, brick: u64) -> Option<u32> {
        self.slots.get(&brick).copied()
    }

    /// The brick's slot, made with `make` when it is missing.
    #[inline]
    pub fn slot_or_insert_with(&mut self, brick: u64, make: impl FnOnce() -> B) -> u32 {
        let bricks = &mut self.bricks;
        *self.slots.entry(brick).or_insert_with(|| {
            bricks.push((brick, make()));
            (bricks.len() - 1) as u32
        })
    }

    #[inline]
    pub fn get(&self, slot: u32) -> &B {
        &self.bricks[slot as usize].1
    }

    #[inline]
    pub fn get_mut(&mut self, slot: u32) -> &mut B {
        &mut self.bricks[slot as usize].1
    }

    /// Room for `n` more bricks; false (instead of an allocation abort)
    /// when the allocator refuses.
    pub fn try_reserve(&mut self, n: usize) -> bool {
        self.bricks.try_reserve_exact(n).is_ok() && self.slots.try_reserve(n).is_ok()
    }

    /// `(brick index, brick)` pairs, in insertion order.
    pub fn iter(&self) -> impl Iterator<Item = (u64, &B)> {
        self.bricks.iter().map(|(k, b)| (*k, b))
    }

    pub fn iter_mut(&mut self) -> impl Iterator<Item = (u64, &mut B)> {
        self.bricks.iter_mut().map(|(k, b)| (*k, b))
    }
}

/// The last brick a walk used, to skip the hash for the next cells.
#[derive(Clone, Copy, Debug)]
pub struct Cursor {
    brick: u64,
    slot: u32,
}

impl Default for Cursor {
    fn default() -> Self {
        // No brick index has bit 39 set.
        Self { brick: u64::MAX, slot: 0 }
    }
}

impl Cursor {
    #[inline]
    pub fn slot_or_insert_with<B>(&mut self, table: &mut BrickTable<B>, brick: u64, make: impl FnOnce() -> B) -> u32 {
        if brick != self.brick {
            self.slot = table.slot_or_insert_with(brick, make);
            self.brick = brick;
        }
        self.slot
    }
}
