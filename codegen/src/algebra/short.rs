//! A short list stored inline: monomials and angles almost always have a handful of
//! entries, and allocating each one was a third of the derivation's time.
//!
//! Kept by hand rather than `smallvec`: with `SmallVec<[T; 4]>` in its place the
//! biped's derivation measured 4 % slower (8 % with `smallvec`'s `union`
//! feature), and derive-and-emit 8 % (BENCHMARKS.md, "Hand-written or a crate").

use std::ops::Deref;

/// Up to `N` items inline, more on the heap; behaves as a slice.
#[derive(Clone)]
pub struct Short<T: Copy + Default, const N: usize> {
    len: usize,
    inline: [T; N],
    heap: Vec<T>,
}

impl<T: Copy + Default, const N: usize> Short<T, N> {
    /// An empty list.
    pub fn new() -> Self {
        Short {
            len: 0,
            inline: [T::default(); N],
            heap: Vec::new(),
        }
    }

    /// Appends an item.
    pub fn push(&mut self, x: T) {
        if self.len < N && self.heap.is_empty() {
            self.inline[self.len] = x;
        } else {
            if self.heap.is_empty() {
                self.heap = self.inline[..self.len].to_vec();
            }
            self.heap.push(x);
        }
        self.len += 1;
    }

    /// The items as a slice.
    pub fn as_slice(&self) -> &[T] {
        if self.heap.is_empty() {
            &self.inline[..self.len]
        } else {
            &self.heap
        }
    }
}

impl<T: Copy + Default, const N: usize> Default for Short<T, N> {
    fn default() -> Self {
        Short::new()
    }
}

impl<T: Copy + Default, const N: usize> Deref for Short<T, N> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        self.as_slice()
    }
}

impl<T: Copy + Default, const N: usize> From<Vec<T>> for Short<T, N> {
    fn from(v: Vec<T>) -> Self {
        if v.len() <= N {
            let mut s = Short::new();
            for x in v {
                s.push(x);
            }
            s
        } else {
            Short {
                len: v.len(),
                inline: [T::default(); N],
                heap: v,
            }
        }
    }
}

impl<T: Copy + Default, const N: usize> FromIterator<T> for Short<T, N> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        let mut s = Short::new();
        for x in iter {
            s.push(x);
        }
        s
    }
}

impl<'a, T: Copy + Default, const N: usize> IntoIterator for &'a Short<T, N> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.as_slice().iter()
    }
}

impl<T: Copy + Default + PartialEq, const N: usize> PartialEq for Short<T, N> {
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl<T: Copy + Default + Eq, const N: usize> Eq for Short<T, N> {}

impl<T: Copy + Default + PartialOrd, const N: usize> PartialOrd for Short<T, N> {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        self.as_slice().partial_cmp(other.as_slice())
    }
}

impl<T: Copy + Default + Ord, const N: usize> Ord for Short<T, N> {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.as_slice().cmp(other.as_slice())
    }
}

impl<T: Copy + Default + std::hash::Hash, const N: usize> std::hash::Hash for Short<T, N> {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.as_slice().hash(state);
    }
}

impl<T: Copy + Default + std::fmt::Debug, const N: usize> std::fmt::Debug for Short<T, N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.as_slice().fmt(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spills_to_the_heap_and_compares_by_content() {
        let small: Short<u32, 2> = vec![1, 2].into();
        let big: Short<u32, 2> = (1..=5).collect();
        assert_eq!(&small[..], &[1, 2]);
        assert_eq!(&big[..], &[1, 2, 3, 4, 5]);
        let mut grown: Short<u32, 2> = Short::new();
        for x in 1..=5 {
            grown.push(x);
        }
        assert_eq!(grown, big);
        assert!(small < big);
    }
}
