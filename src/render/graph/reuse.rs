//! What one frame's graph leaves for the next: the memory of its lists, and its aliasing
//! figures. On lavapipe a frame's first large allocation costs more than the rest of its
//! declaration: the driver's threads have just run on the same cores, and the allocator's
//! first request past its per-thread cache walks the chunks the last frame freed (10-15 us
//! of the demo's 0.1 ms, measured with laps inside a declaration).

use super::alias::AliasingFigures;
use super::declare::{Graph, PassDecl, Record, Resource};

/// A frame graph's lists, empty, with the room the last frame used.
#[derive(Default)]
pub struct GraphReuse {
    pub(super) resources: Vec<Resource>,
    /// Emptied: their record closures borrowed the last frame, whose lifetime this one outlives.
    pub(super) passes: Vec<(PassDecl, Record<'static>)>,
    pub(super) figures: AliasingFigures,
}

impl<'a> Graph<'a> {
    /// A graph in the lists the last frame's left in `reuse` ([`Graph::execute_reusing`] gives
    /// them back), so that declaring a frame allocates none of them again.
    pub fn reusing(reuse: &mut GraphReuse) -> Graph<'a> {
        let resources = std::mem::take(&mut reuse.resources);
        Graph { resources, passes: relabel(std::mem::take(&mut reuse.passes)) }
    }
}

/// `passes`, emptied, as a list for closures of another lifetime; the same memory wherever the
/// standard library collects a mapped `IntoIter` in place (it does for equal layouts: closures
/// that differ only in what they borrow), otherwise a new list.
pub(super) fn relabel<'a, 'b>(mut passes: Vec<(PassDecl, Record<'a>)>) -> Vec<(PassDecl, Record<'b>)> {
    passes.clear();
    passes.into_iter().map(|_| unreachable!("the list was emptied")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_emptied_list_of_passes_keeps_its_memory_for_the_next_frame() {
        let borrowed = String::from("borrowed by the closure");
        let mut frame: Vec<(PassDecl, Record)> = Vec::with_capacity(32);
        let at = frame.as_ptr() as usize;
        let decl = PassDecl {
            name: "a".into(),
            queue: super::super::Queue::Graphics,
            uses: Vec::new(),
            side_effects: false,
            untimed: false,
        };
        frame.push((
            decl,
            Box::new(|_| {
                let _ = borrowed.len();
                Ok(())
            }),
        ));
        let next: Vec<(PassDecl, Record<'static>)> = relabel(frame);
        assert!(next.is_empty());
        assert_eq!((next.as_ptr() as usize, next.capacity()), (at, 32), "a new allocation each frame");
    }
}
