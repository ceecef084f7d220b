//! Every fixed capacity of corvid, in one place.
//!
//! Wire messages, tool models and controller buffers are sized by these constants. Changing one
//! changes the layout of the bus messages and therefore the schema hash of the record log: old logs
//! then refuse to open with a clear error instead of being misread.

/// Tools a scene can hold (the paper's cell has three: stick, L-hook, Y-hook).
pub const MAX_TOOLS: usize = 4;
/// Line segments of one tool (stick 1, L-hook 2, Y-hook 3; room for custom polyline tools).
pub const MAX_SEGMENTS: usize = 8;
/// Manoeuvrability key points `P◇` of one tool.
pub const MAX_KEY_POINTS: usize = 16;
/// Wall polylines in a scene (pockets, slots, U-shapes).
pub const MAX_WALLS: usize = 4;
/// Vertices of one wall polyline.
pub const MAX_WALL_POINTS: usize = 8;
/// Motion functions in one plan (the paper's longest, tool sharing, has 9).
pub const MAX_PLAN_STEPS: usize = 24;
/// Arms in a cell.
pub const MAX_ARMS: usize = 2;
