//! Hashed 8 x 8 x 8 bricks of cells: storage that grows with the observed
//! volume, not with the volume the keys can address.
//!
//! Bricks are found through chunks of 16^3 brick slots (one hash per chunk,
//! then an array index), and a walk keeps the last brick and chunk it used
//! (`Cursor`): a beam crosses a brick in a few cells and a chunk in a
//! hundred. Inside a brick cells are in Morton order, so the 16 cells of a
//! cache line are a 4 x 2 x 2 block that a beam crosses in a few steps,
//! and each octant of a brick is one run of cells.

use hashbrown::HashMap;

use super::key::{pack, unpack, Key, Packed};

/// Cells per brick side (a brick is a depth-13 node of OctoMap's tree).
pub const SIDE: usize = 8;
pub const SHIFT: u32 = 3;
pub const CELLS: usize = SIDE * SIDE * SIDE;

/// Brick slots per chunk side.
const CHUNK_SHIFT: u32 = 4;
const CHUNK_SLOTS: usize = 1 << (3 * CHUNK_SHIFT);
const NO_SLOT: u32 = u32::MAX;

/// Brick index fields (13 bits each) in a packed brick index.
const BRICK_FIELDS: u64 = 0x1fff | 0x1fff << 21 | 0x1fff << 42;

/// The brick holding a packed cell: its key's fields shifted down.
#[inline]
pub fn brick_in(p: Packed) -> u64 {
    (p >> SHIFT) & BRICK_FIELDS
}

#[inline]
pub fn brick_of(key: Key) -> u64 {
    brick_in(pack(key))
}

/// Bits 0, 1, 2 of `v` spread to bits 0, 3, 6.
const fn spread(v: usize) -> usize {
    (v & 1) | (v & 2) << 2 | (v & 4) << 4
}

/// Morton order of the cells of a brick, by `x + 8 y + 64 z`.
const MORTON: [u16; CELLS] = {
    let mut t = [0u16; CELLS];
    let mut i = 0;
    while i < CELLS {
        t[i] = (spread(i & 7) | spread((i >> 3) & 7) << 1 | spread(i >> 6) << 2) as u16;
        i += 1;
    }
    t
};

#[inline]
const fn compact(v: usize) -> u16 {
    ((v & 1) | (v >> 2) & 2 | (v >> 4) & 4) as u16
}

/// A packed cell's place inside its brick: Morton order, x in the lowest
/// bit (OctoMap's child index at each level).
#[inline]
pub fn cell_in(p: Packed) -> usize {
    MORTON[(p & 7) as usize | (p >> 18) as usize & 0x38 | (p >> 36) as usize & 0x1c0] as usize
}

#[inline]
pub fn cell_of(key: Key) -> usize {
    cell_in(pack(key))
}

/// The first (lowest) key of a brick.
#[inline]
pub fn brick_origin(brick: u64) -> Key {
    unpack(brick << SHIFT)
}

/// The key of cell `cell` in the brick whose first key is `origin`.
#[inline]
pub fn cell_key(origin: Key, cell: usize) -> Key {
    [origin[0] + compact(cell), origin[1] + compact(cell >> 1), origin[2] + compact(cell >> 2)]
}

/// The chunk of a brick and the brick's place in it.
#[inline]
fn chunk_of(brick: u64) -> (u64, usize) {
    const CHUNK_FIELDS: u64 = 0x1ff | 0x1ff << 21 | 0x1ff << 42;
    let chunk = (brick >> CHUNK_SHIFT) & CHUNK_FIELDS;
    let within = (brick & 0xf) | (brick >> 17) & 0xf0 | (brick >> 34) & 0xf00;
    (chunk, within as usize)
}

/// Bricks of type `B` by brick index, in insertion order; slots are stable.
#[derive(Clone, Debug)]
pub struct BrickTable<B> {
    chunks: HashMap<u64, u32>,
    directory: Vec<Box<[u32; CHUNK_SLOTS]>>,
    bricks: Vec<(u64, B)>,
}

impl<B> Default for BrickTable<B> {
    fn default() -> Self {
        Self { chunks: HashMap::new(), directory: Vec::new(), bricks: Vec::new() }
    }
}

impl<B> BrickTable<B> {
    pub fn len(&self) -> usize {
        self.bricks.len()
    }

    #[inline]
    pub fn slot(&self, brick: u64) -> Option<u32> {
        let (chunk, within) = chunk_of(brick);
        let dir = *self.chunks.get(&chunk)?;
        let slot = self.directory[dir as usize][within];
        (slot != NO_SLOT).then_some(slot)
    }

    fn chunk_or_insert(&mut self, chunk: u64) -> u32 {
        let directory = &mut self.directory;
        *self.chunks.entry(chunk).or_insert_with(|| {
            directory.push(Box::new([NO_SLOT; CHUNK_SLOTS]));
            (directory.len() - 1) as u32
        })
    }

    /// The slot of `brick` in chunk `dir`, made with `make` when missing.
    #[inline]
    fn slot_in(&mut self, dir: u32, brick: u64, within: usize, make: impl FnOnce() -> B) -> u32 {
        let slot = &mut self.directory[dir as usize][within];
        if *slot == NO_SLOT {
            *slot = self.bricks.len() as u32;
            self.bricks.push((brick, make()));
        }
        *slot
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
        self.bricks.try_reserve_exact(n).is_ok()
    }

    /// `(brick index, brick)` pairs, in insertion order.
    pub fn iter(&self) -> impl Iterator<Item = (u64, &B)> {
        self.bricks.iter().map(|(k, b)| (*k, b))
    }
}

/// The last brick and chunk a walk used, to skip the lookups for the next
/// cells. Valid for one table (slots never move).
#[derive(Clone, Copy, Debug)]
pub struct Cursor {
    brick: u64,
    slot: u32,
    chunk: u64,
    dir: u32,
}

impl Default for Cursor {
    fn default() -> Self {
        // No brick or chunk index has bit 63 set.
        Self { brick: u64::MAX, slot: 0, chunk: u64::MAX, dir: 0 }
    }
}

impl Cursor {
    /// The slot of `brick`, made with `make` when missing.
    #[inline(always)]
    pub fn slot_or_insert_with<B>(&mut self, table: &mut BrickTable<B>, brick: u64, make: impl FnOnce() -> B) -> u32 {
        if brick == self.brick {
            return self.slot;
        }
        self.move_to(table, brick, make)
    }

    #[inline(never)]
    fn move_to<B>(&mut self, table: &mut BrickTable<B>, brick: u64, make: impl FnOnce() -> B) -> u32 {
        let (chunk, within) = chunk_of(brick);
        if chunk != self.chunk {
            self.dir = table.chunk_or_insert(chunk);
            self.chunk = chunk;
        }
        self.slot = table.slot_in(self.dir, brick, within, make);
        self.brick = brick;
        self.slot
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_and_bricks_invert() {
        for cell in 0..CELLS {
            let k = cell_key([800, 1600, 65528], cell);
            assert_eq!(cell_of(k), cell);
            assert_eq!(brick_origin(brick_of(k)), [800, 1600, 65528]);
        }
        // An octant of the brick is one run of 64 cells.
        assert_eq!(cell_of([4, 0, 0]), 64);
        assert_eq!(cell_of([0, 4, 0]), 128);
        assert_eq!(cell_of([7, 7, 7]), 511);
    }

    #[test]
    fn slots_are_found_again_through_cursor_and_table() {
        let mut t = BrickTable::default();
        let mut c = Cursor::default();
        let bricks: Vec<u64> =
            [[0u16, 0, 0], [8, 0, 0], [65528, 65528, 65528], [128, 0, 0], [0, 8, 0]].map(brick_of).to_vec();
        for (i, &b) in bricks.iter().enumerate() {
            assert_eq!(c.slot_or_insert_with(&mut t, b, || i), i as u32);
        }
        assert_eq!(c.slot_or_insert_with(&mut t, bricks[4], || 99), 4);
        for (i, &b) in bricks.iter().enumerate() {
            assert_eq!(t.slot(b), Some(i as u32));
            assert_eq!(*t.get(i as u32), i);
        }
        assert_eq!(t.slot(brick_of([16, 0, 0])), None);
    }
}
