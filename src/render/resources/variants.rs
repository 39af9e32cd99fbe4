//! One shape for every pipeline that comes in variants: made the first time its key is asked
//! for, kept for the owner's life, and counted, so tests and the profiler can see that a steady
//! frame makes none. The key says what varies (a mesh pipeline's material state, the lighting
//! resolve's light kinds, the tonemap operator and fog, a present target's format); every
//! pipeline in it is made through the renderer's persisted `VkPipelineCache`.

use crate::vk::VkResult;
use std::collections::HashMap;
use std::hash::Hash;

pub struct Variants<K, V> {
    made: HashMap<K, V>,
    /// How many variants were made so far.
    pub created: u64,
}

impl<K, V> Default for Variants<K, V> {
    fn default() -> Self {
        Variants { made: HashMap::new(), created: 0 }
    }
}

impl<K: Copy + Eq + Hash + std::fmt::Debug, V> Variants<K, V> {
    /// The variant for `key`, made by `make` if it is the first time `key` is asked for.
    pub fn get_or_make(&mut self, key: K, make: impl FnOnce(&K) -> VkResult<V>) -> VkResult<&V> {
        if !self.made.contains_key(&key) {
            let variant = make(&key)?;
            log::debug!("created pipeline variant {key:?}");
            self.created += 1;
            self.made.insert(key, variant);
        }
        Ok(&self.made[&key])
    }

    /// The variant made for `key`, if it was.
    pub fn get(&self, key: &K) -> Option<&V> {
        self.made.get(key)
    }

    /// Every variant made so far (for shader hot reload to rebuild).
    pub fn all_mut(&mut self) -> impl Iterator<Item = &mut V> {
        self.made.values_mut()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_variant_is_made_once_per_key() {
        let mut variants: Variants<u32, String> = Variants::default();
        let mut calls = 0;
        for key in [1, 2, 1, 1, 2, 3] {
            variants
                .get_or_make(key, |k| {
                    calls += 1;
                    Ok(format!("pipeline {k}"))
                })
                .unwrap();
        }
        assert_eq!((calls, variants.created), (3, 3));
        assert_eq!(variants.get(&2).map(String::as_str), Some("pipeline 2"));
    }

    #[test]
    fn a_failed_make_leaves_nothing_behind() {
        let mut variants: Variants<u32, u32> = Variants::default();
        let failed = variants.get_or_make(7, |_| Err(crate::vk::VkError::NoDevice(String::new())));
        assert!(failed.is_err());
        assert_eq!((variants.get(&7), variants.created), (None, 0));
        assert_eq!(variants.get_or_make(7, |_| Ok(1)).unwrap(), &1);
    }
}
