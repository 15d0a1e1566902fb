; Three blocks from the table into a tower on its base: block_a, then block_b, then block_c.
(define (problem three-block-tower)
  (:domain tower)
  (:objects panda - robot
            block_a block_b block_c - block
            table tower_base - surface
            on_block_a on_block_b on_block_c - top)
  (:init (hand-empty panda)
         (on block_a table) (on block_b table) (on block_c table)
         (clear block_a) (clear block_b) (clear block_c)
         (top-of on_block_a block_a) (top-of on_block_b block_b) (top-of on_block_c block_c))
  (:goal (and (on block_a tower_base) (on block_b on_block_a) (on block_c on_block_b))))
