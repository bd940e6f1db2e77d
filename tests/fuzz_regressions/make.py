#!/usr/bin/env python3
"""Writes the loader regressions of issue 8 (each once a panic or an abort) from the spec
fixture's skinned, animated triangle; tests/fuzz.rs checks each against expected.txt.
Inputs the fuzzers found are kept here as they were written to target/fuzz-failures."""
import base64, copy, json, os

here = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(here, "../fixtures/spec/animation_pointer.gltf")) as f:
    base = json.load(f)


def case(name, change):
    doc = copy.deepcopy(base)
    change(doc)
    with open(os.path.join(here, name), "w") as f:
        json.dump(doc, f)


def empty_image(d):
    d["images"] = [{}]
    d["textures"] = [{"source": 0}]
    d["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    d["meshes"][0]["primitives"][0]["material"] = 0


def joints_beyond_skin(d):
    uri = d["buffers"][0]["uri"]
    data = bytearray(base64.b64decode(uri.split(",", 1)[1]))
    data[36 + 1] = 7  # vertex 0, component 1 (weight 0.5): joint 7 of a 2-joint skin
    d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(data).decode()


case("empty_image.gltf", empty_image)
case("primitive_without_position.gltf",
     lambda d: d["meshes"][0]["primitives"][0].update(attributes={}))
case("target_path_foo.gltf",
     lambda d: d["animations"][0]["channels"][0]["target"].update(path="foo"))
case("target_node_out_of_range.gltf",
     lambda d: d["animations"][0]["channels"][0]["target"].update(node=1000))
case("position_index_out_of_range.gltf",
     lambda d: d["meshes"][0]["primitives"][0]["attributes"].update(POSITION=1000))
case("sparse_count_0_huge_offset.gltf",
     lambda d: d["accessors"][0].update(sparse={
         "count": 0, "indices": {"bufferView": 0, "byteOffset": 4000000000, "componentType": 5123},
         "values": {"bufferView": 0}}))
case("joints_component_1_beyond_skin.gltf", joints_beyond_skin)
case("uri_splitting_a_character.gltf", lambda d: d["buffers"][0].update(uri="%aé.bin"))
case("position_count_2_pow_31.gltf", lambda d: d["accessors"][0].update(count=2**31))
case("ibm_count_2_pow_30.gltf", lambda d: d["accessors"][3].update(count=2**30))
case("animation_count_2_pow_30.gltf", lambda d: d["accessors"][5].update(count=2**30))
case("unbacked_count_2_pow_30.gltf",
     lambda d: (d["accessors"][0].pop("bufferView"), d["accessors"][0].update(count=2**30)))
