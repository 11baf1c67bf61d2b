#pragma once
// Ids for QUndoCommand::id(): commands with the same id may merge (slider drags, profile drags).

namespace drapery {

enum CommandId : int {
    kSetClothParamsId = 1001,
    kSetRenderSettingsId = 1002,
    kEditFoldProfileId = 1003,
    kSetCollidersId = 1004,
    kSetOverlayId = 1005,
};

}  // namespace drapery
