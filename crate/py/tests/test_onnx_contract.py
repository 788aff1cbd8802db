"""The ONNX contract from Python: hostile models of issue 38 are refused by
the same allow-list and shape inference as the CLI and the page (one loader,
sttw_core's), as a PolicyError naming what breaks the contract, and never
take the process down."""

import numpy as np
import onnx
import pytest
from onnx import TensorProto, helper

import sttw

GRID = [1, 1, 41, 41]
STATE = [1, 10]


def model(nodes, inits=(), output="y", output_shape=(1, 1), opset=17):
    """An actor-shaped graph: the contract's two inputs, `nodes`, one output."""
    graph = helper.make_graph(
        nodes,
        "hostile",
        [
            helper.make_tensor_value_info("grid", TensorProto.FLOAT, GRID),
            helper.make_tensor_value_info("state", TensorProto.FLOAT, STATE),
        ],
        [helper.make_tensor_value_info(output, TensorProto.FLOAT, list(output_shape))],
        initializer=list(inits),
    )
    return helper.make_model(graph, opset_imports=[helper.make_opsetid("", opset)]).SerializeToString()


def refused(tmp_path, name, data):
    path = tmp_path / f"{name}.onnx"
    path.write_bytes(data)
    with pytest.raises(sttw.PolicyError) as e:
        sttw.load_policy(path)
    return str(e.value)


def test_an_op_outside_the_allow_list_is_named(tmp_path):
    pads = helper.make_tensor("pads", TensorProto.INT64, [8], [0, 0, 4_000_000, 0, 0, 0, 4_000_000, 0])
    data = model([helper.make_node("Pad", ["grid", "pads"], ["y"])], [pads])
    msg = refused(tmp_path, "pad", data)
    assert "Pad" in msg, msg
    depth = helper.make_tensor("depth", TensorProto.INT64, [1], [4_000_000])
    values = helper.make_tensor("values", TensorProto.FLOAT, [2], [0.0, 1.0])
    data = model([helper.make_node("OneHot", ["state", "depth", "values"], ["y"])], [depth, values])
    assert "OneHot" in refused(tmp_path, "onehot", data)


def test_huge_intermediate_tensors_are_refused_before_anything_is_allocated(tmp_path):
    # A broadcasting Add of 1e6 x 1e6, and a Conv whose pads make its output huge.
    a = helper.make_tensor("a", TensorProto.FLOAT, [1_000_000, 1], np.zeros(1_000_000, np.float32))
    b = helper.make_tensor("b", TensorProto.FLOAT, [1, 1_000_000], np.zeros(1_000_000, np.float32))
    msg = refused(tmp_path, "add", model([helper.make_node("Add", ["a", "b"], ["y"])], [a, b]))
    assert "Add" in msg or "elements" in msg, msg
    w = helper.make_tensor("w", TensorProto.FLOAT, [4, 1, 5, 5], np.zeros(100, np.float32))
    conv = helper.make_node("Conv", ["grid", "w"], ["y"], kernel_shape=[5, 5], pads=[40000, 40000, 40000, 40000])
    assert refused(tmp_path, "conv", model([conv], [w]))


def test_a_concat_of_thousands_of_inputs_and_a_graph_with_two_outputs_are_refused(tmp_path):
    concat = helper.make_node("Concat", ["state"] * 9000, ["y"], axis=1)
    assert "9000" in refused(tmp_path, "concat", model([concat]))
    graph = helper.make_graph(
        [helper.make_node("Relu", ["state"], ["y"]), helper.make_node("Tanh", ["state"], ["z"])],
        "two",
        [
            helper.make_tensor_value_info("grid", TensorProto.FLOAT, GRID),
            helper.make_tensor_value_info("state", TensorProto.FLOAT, STATE),
        ],
        [
            helper.make_tensor_value_info("y", TensorProto.FLOAT, STATE),
            helper.make_tensor_value_info("z", TensorProto.FLOAT, STATE),
        ],
    )
    data = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)]).SerializeToString()
    assert "output" in refused(tmp_path, "two_outputs", data)


def test_the_committed_actor_still_loads(repo):
    onnx.checker.check_model(str(repo / "models" / "td3_actor.onnx"))
    policy = sttw.load_policy(repo / "models" / "td3_actor.onnx")
    assert policy is not None
