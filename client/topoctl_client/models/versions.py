from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define

T = TypeVar("T", bound="Versions")


@_attrs_define
class Versions:
    """Versions of topoctl, Python and the libraries an answer depends on.

    Attributes:
        clarabel (str): Version of Clarabel.
        cvxpy (str): Version of CVXPY.
        fastapi (str): Version of FastAPI.
        highspy (str): Version of highspy (HiGHS).
        networkx (str): Version of networkx.
        numpy (str): Version of numpy.
        pydantic (str): Version of pydantic.
        python (str): Version of Python.
        scipy (str): Version of scipy.
        topoctl (str): Version of topoctl.
    """

    clarabel: str
    cvxpy: str
    fastapi: str
    highspy: str
    networkx: str
    numpy: str
    pydantic: str
    python: str
    scipy: str
    topoctl: str

    def to_dict(self) -> dict[str, Any]:
        clarabel = self.clarabel

        cvxpy = self.cvxpy

        fastapi = self.fastapi

        highspy = self.highspy

        networkx = self.networkx

        numpy = self.numpy

        pydantic = self.pydantic

        python = self.python

        scipy = self.scipy

        topoctl = self.topoctl

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "clarabel": clarabel,
                "cvxpy": cvxpy,
                "fastapi": fastapi,
                "highspy": highspy,
                "networkx": networkx,
                "numpy": numpy,
                "pydantic": pydantic,
                "python": python,
                "scipy": scipy,
                "topoctl": topoctl,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        clarabel = d.pop("clarabel")

        cvxpy = d.pop("cvxpy")

        fastapi = d.pop("fastapi")

        highspy = d.pop("highspy")

        networkx = d.pop("networkx")

        numpy = d.pop("numpy")

        pydantic = d.pop("pydantic")

        python = d.pop("python")

        scipy = d.pop("scipy")

        topoctl = d.pop("topoctl")

        versions = cls(
            clarabel=clarabel,
            cvxpy=cvxpy,
            fastapi=fastapi,
            highspy=highspy,
            networkx=networkx,
            numpy=numpy,
            pydantic=pydantic,
            python=python,
            scipy=scipy,
            topoctl=topoctl,
        )

        return versions
