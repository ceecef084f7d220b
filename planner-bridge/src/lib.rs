//! # planner-bridge — from a sentence to motion functions (not built yet: issue #9)
//!
//! What it will own: problem building from the instruction and the scene, the embedded local
//! planner (optimal plans over grasp/approach/interact/stepping/pass/release), the
//! OpenAI-compatible LLM backend, the validator every plan passes before anything moves, the
//! executive that runs plans on both arms, the fine-tuning dataset and the evaluation suites.
//!
//! Why a separate process: planning is slow and may wait on a network; nothing in it may stall a
//! servo loop.
