# One node of the decision-analysis graph (001 III-F, 000 3.7).
uint8 DECISION=0
uint8 CHANCE=1
uint8 LEAF=2
int32 id
uint8 type
uint32 viewpoint_id                # chance nodes: the viewpoint visited
uint32[] object_ids
float64 utility                    # expected utility below this node
float64 probability                # chance nodes: success probability
float32 control_length_m           # length of the control edge that leads here
int32[] children                   # node ids; chance nodes: [on_success, on_failure] (4 for joint nodes)
string[] outcome_labels
